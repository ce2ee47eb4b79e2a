#!/usr/bin/env python3
"""Writes object masks the way SAM / Grounded-SAM / Detectron2 users hand them over, for
tests/segmentation/mask_formats_test.cpp: a COCO dataset JSON (compressed RLE, uncompressed RLE
and a polygon, with categories), a SAM automatic-mask-generator list (compressed RLE, no names),
a folder of one PNG per object, and each object's true mask as a PGM.

The RLE follows the COCO format as documented in pycocotools (maskApi.c): runs over the pixels in
column-major order, starting with a run of background; the compressed string stores each count
in 5-bit groups, least significant first, as characters from '0' (48), bit 0x20 meaning "more
groups follow"; from the fourth count on (index > 2) the count minus the count two before is
stored. Written here from that description, independently of the C++ reader.

usage: write_coco_masks.py OUT_DIR WIDTH HEIGHT
"""
import json
import os
import struct
import sys
import zlib


def rle_counts(mask, width, height):
    counts, current, run = [], 0, 0
    for x in range(width):          # column-major: down each column in turn
        for y in range(height):
            value = mask[y][x]
            if value != current:
                counts.append(run)
                current, run = value, 0
            run += 1
    counts.append(run)
    return counts


def rle_string(counts):
    out = []
    for i, c in enumerate(counts):
        x = c - counts[i - 2] if i > 2 else c
        more = True
        while more:
            ch = x & 0x1F
            x >>= 5                  # arithmetic shift: negative differences stay negative
            more = (x != -1) if (ch & 0x10) else (x != 0)
            if more:
                ch |= 0x20
            out.append(chr(ch + 48))
    return "".join(out)


def write_png(path, mask, width, height):
    raw = b"".join(b"\x00" + bytes(255 if v else 0 for v in row) for row in mask)
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)


def write_pgm(path, mask, width, height):
    with open(path, "wb") as f:
        f.write(b"P5 %d %d 255\n" % (width, height))
        f.write(b"".join(bytes(255 if v else 0 for v in row) for row in mask))


def main():
    out, width, height = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    os.makedirs(os.path.join(out, "folder"), exist_ok=True)
    cx, cy, r = width * 0.65, height * 0.55, height * 0.2
    masks = {
        # a box: the mug
        "mug": [[1 if width * 0.15 <= x < width * 0.35 and height * 0.3 <= y < height * 0.7 else 0
                 for x in range(width)] for y in range(height)],
        # a disc: the plate
        "plate": [[1 if (x - cx) ** 2 + (y - cy) ** 2 <= r * r else 0 for x in range(width)] for y in range(height)],
    }
    # a triangle given as a polygon: the spoon (its true mask is what a filled polygon covers)
    tri = [(width * 0.4, height * 0.1), (width * 0.55, height * 0.1), (width * 0.475, height * 0.28)]
    def inside(x, y):
        (x1, y1), (x2, y2), (x3, y3) = tri
        d1 = (x - x2) * (y1 - y2) - (x1 - x2) * (y - y2)
        d2 = (x - x3) * (y2 - y3) - (x2 - x3) * (y - y3)
        d3 = (x - x1) * (y3 - y1) - (x3 - x1) * (y - y1)
        return not ((d1 < 0 or d2 < 0 or d3 < 0) and (d1 > 0 or d2 > 0 or d3 > 0))
    masks["spoon"] = [[1 if inside(x, y) else 0 for x in range(width)] for y in range(height)]

    size = [height, width]
    coco = {
        "images": [{"id": 7, "file_name": "frame.png", "width": width, "height": height}],
        "categories": [{"id": 1, "name": "mug"}, {"id": 2, "name": "plate"}, {"id": 3, "name": "spoon"}],
        "annotations": [
            {"id": 1, "image_id": 7, "category_id": 1, "iscrowd": 0,
             "segmentation": {"size": size, "counts": rle_string(rle_counts(masks["mug"], width, height))}},
            {"id": 2, "image_id": 7, "category_id": 2, "iscrowd": 1,
             "segmentation": {"size": size, "counts": rle_counts(masks["plate"], width, height)}},
            {"id": 3, "image_id": 7, "category_id": 3, "iscrowd": 0,
             "segmentation": [[c for p in tri for c in p]]},
        ],
    }
    with open(os.path.join(out, "coco.json"), "w") as f:
        json.dump(coco, f)
    sam = [{"segmentation": {"size": size, "counts": rle_string(rle_counts(masks[n], width, height))},
            "area": sum(map(sum, masks[n])), "predicted_iou": 0.97, "stability_score": 0.95}
           for n in ("mug", "plate")]
    with open(os.path.join(out, "sam.json"), "w") as f:
        json.dump(sam, f)
    for name, mask in masks.items():
        write_png(os.path.join(out, "folder", name + ".png"), mask, width, height)
        write_pgm(os.path.join(out, name + ".pgm"), mask, width, height)


if __name__ == "__main__":
    main()
