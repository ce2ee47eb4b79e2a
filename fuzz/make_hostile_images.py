#!/usr/bin/env python3
"""Writes the hostile images of fuzz/regressions/image_decode/: small files whose headers declare a
frame far larger than 8192 x 8192, or than their bytes could hold, one or more per format that
OpenCV's imgcodecs would open. Each file is the fuzz harness's input: one byte (the depth scale
choice) and then the image. `--plain DIR` also writes them without that byte (for timing the
command line on them). Run from anywhere."""
import os
import struct
import sys

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "regressions", "image_decode")


def tiff(directories, little=True):
    """A classic TIFF; each directory a list of (tag, type, values) with SHORT=3 / LONG=4."""
    e = "<" if little else ">"
    out = bytearray(b"II*\0" if little else b"MM\0*")
    out += struct.pack(e + "I", 8)
    pixels_at = None
    for index, entries in enumerate(directories):
        start = len(out)
        extra = bytearray()
        body = bytearray(struct.pack(e + "H", len(entries)))
        after = start + 2 + 12 * len(entries) + 4
        for tag, typ, values in entries:
            size = 2 if typ == 3 else 4
            packed = b"".join(struct.pack(e + ("H" if typ == 3 else "I"), v) for v in values)
            if len(packed) <= 4:
                body += struct.pack(e + "HHI", tag, typ, len(values)) + packed.ljust(4, b"\0")
            else:
                body += struct.pack(e + "HHI", tag, typ, len(values)) + struct.pack(e + "I", after + len(extra))
                extra += packed
        last = index + 1 == len(directories)
        next_at = 0 if last else after + len(extra) + 16
        body += struct.pack(e + "I", next_at)
        out += body + extra
        out += bytes(16)  # a few pixel bytes
        pixels_at = pixels_at or after + len(extra)
    return bytes(out)


def tiff_dir(width, height, bits=(8,), samples=1, compression=1, tile=None, strip_at=8):
    entries = [(256, 4, [width]), (257, 4, [height]), (258, 3, list(bits)), (259, 3, [compression]),
               (262, 3, [1 if samples == 1 else 2]), (277, 3, [samples])]
    if tile:
        entries += [(322, 4, [tile[0]]), (323, 4, [tile[1]]), (324, 4, [strip_at]), (325, 4, [16])]
    else:
        entries += [(273, 4, [strip_at]), (278, 4, [height]), (279, 4, [16])]
    return entries


def bmp(width, height, bits=24, compression=0):
    info = struct.pack("<IiiHHIIiiII", 40, width, height, 1, bits, compression, 0, 2835, 2835, 0, 0)
    pixels = bytes(16)
    header = struct.pack("<2sIHHI", b"BM", 14 + len(info) + len(pixels), 0, 0, 14 + len(info))
    return header + info + pixels


def png(width, height, depth=8, colour=2):
    import zlib
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    ihdr = struct.pack(">IIBBBBB", width, height, depth, colour, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(bytes(64))) + chunk(b"IEND", b"")


def jpeg_huge():
    # A baseline JPEG's start: SOI, a quantisation table, a frame header of 32000 x 32000, a Huffman
    # table and the scan header with a few bytes of scan data.
    dqt = b"\xff\xdb" + struct.pack(">H", 67) + b"\0" + bytes(range(1, 65))
    sof = b"\xff\xc0" + struct.pack(">HBHHB", 11, 8, 32000, 32000, 1) + b"\x01\x11\x00"
    dht = b"\xff\xc4" + struct.pack(">H", 31) + b"\x00" + bytes([0, 1, 5, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0]) + bytes(range(12))
    sos = b"\xff\xda" + struct.pack(">HB", 8, 1) + b"\x01\x00\x00\x3f\x00"
    return b"\xff\xd8" + dqt + sof + dht + sos + bytes(32) + b"\xff\xd9"


FILES = {
    # Read, header checked.
    "png_declares_huge_frame.bin": png(32000, 32000),
    "png_more_than_it_holds.bin": png(8192, 8192, 16, 6),
    "jpeg_frame_32000_square.bin": jpeg_huge(),
    "tiff_declares_huge_frame.bin": tiff([tiff_dir(32000, 32000, (8, 8, 8), 3)]),
    "tiff_more_than_it_holds.bin": tiff([tiff_dir(8000, 8000, (32, 32, 32, 32), 4, compression=8)]),
    "tiff_big_endian_huge.bin": tiff([tiff_dir(32000, 32000)], little=False),
    "tiff_second_directory_huge.bin": tiff([tiff_dir(4, 4), tiff_dir(32000, 32000, (16,))]),
    "tiff_huge_tiles.bin": tiff([tiff_dir(64, 64, compression=8, tile=(1 << 20, 1 << 20))]),
    "tiff_128_bit_samples.bin": tiff([tiff_dir(64, 64, bits=(128,))]),
    "tiff_ccitt_fax.bin": tiff([tiff_dir(8000, 8000, bits=(1,), compression=4)]),
    "bmp_declares_huge_frame.bin": bmp(32000, 32000),
    "bmp_more_than_it_holds.bin": bmp(8000, -8000, 32),
    "bmp_rle8_more_than_it_holds.bin": bmp(8000, 8000, 8, 1),
    "pgm_declares_huge_frame.bin": b"P5\n32000 32000\n255\n" + bytes(16),
    "ppm_more_than_it_holds.bin": b"P6\n# a comment\n8000 8000\n65535\n" + bytes(16),
    "pbm_text_more_than_it_holds.bin": b"P1\n8000 8000\n0 1 0 1\n",
    "pam_more_than_it_holds.bin": b"P7\nWIDTH 8000\nHEIGHT 8000\nDEPTH 4\nMAXVAL 65535\nTUPLTYPE RGB_ALPHA\nENDHDR\n" + bytes(16),
    "pfm_more_than_it_holds.bin": b"PF\n8000 8000\n-1.0\n" + bytes(16),
    # Not read: refused by their signature.
    "webp_declares_huge_frame.bin": b"RIFF" + struct.pack("<I", 30) + b"WEBPVP8X" + struct.pack("<I", 10) + b"\x00\x00\x00\x00"
                                    + (16383 - 1).to_bytes(3, "little") + (16383 - 1).to_bytes(3, "little") + bytes(8),
    "jpeg2000_declares_huge_frame.bin": b"\xff\x4f\xff\x51" + struct.pack(">HHIIIIIIIIH", 41, 0, 32000, 32000, 0, 0, 32000, 32000, 0, 0, 1)
                                        + b"\x07\x01\x01" + b"\xff\xd9",
    "openexr_declares_huge_frame.bin": b"\x76\x2f\x31\x01" + struct.pack("<I", 2) + b"dataWindow\0box2i\0" + struct.pack("<Iiiii", 16, 0, 0, 31999, 31999) + b"\0",
    "radiance_hdr_declares_huge_frame.bin": b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 32000 +X 32000\n" + bytes(16),
    "sun_raster_declares_huge_frame.bin": struct.pack(">IIIIIIII", 0x59A66A95, 32000, 32000, 24, 32000 * 32000 * 3, 1, 0, 0) + bytes(16),
    "gif_declares_huge_frame.bin": b"GIF89a" + struct.pack("<HHBBB", 65535, 65535, 0, 0, 0) + b";",
    "dicom_preamble.bin": bytes(128) + b"DICM" + bytes(16),
    "bigtiff_declares_huge_frame.bin": b"II+\0" + struct.pack("<HHQ", 8, 0, 16) + bytes(16),
    # imgcodecs hands these to GDAL's NITF and DTED drivers.
    "nitf_opened_by_gdal.bin": b"NITF02.10" + b"x" * 64,
    "dted_opened_by_gdal.bin": b"x" * 140 + b"DTED" + b"x" * 16,
}


def main():
    plain = sys.argv[2] if len(sys.argv) > 2 and sys.argv[1] == "--plain" else None
    for name, data in FILES.items():
        with open(os.path.join(HERE, name), "wb") as f:
            f.write(b"\x01" + data)
        if plain:
            os.makedirs(plain, exist_ok=True)
            with open(os.path.join(plain, name), "wb") as f:
                f.write(data)
    print(f"wrote {len(FILES)} files to {HERE}" + (f" and {plain}" if plain else ""))


if __name__ == "__main__":
    main()
