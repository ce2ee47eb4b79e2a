// Object masks in the forms segmenters write them: COCO-style JSON (run-length encoded masks,
// compressed or not, and polygons, with category names; what SAM, Grounded-SAM and Detectron2
// write) and a folder of one PNG per object (the file name is the object's name).
#pragma once

#include "core/result.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace gw::segmentation {

// One object's mask (CV_8U, non-zero = the object) and its name.
struct NamedMask {
  std::string name;
  cv::Mat mask;
};

// COCO RLE: runs alternate background / object, starting with background, over the pixels in
// column-major order (down the first column, then the next). The counts are a list of numbers
// (uncompressed RLE) or COCO's compressed text (6 bits a character: 5 of value, 1 "more"; from the
// third run on, each count is stored as its difference to the count two before).
Result<std::vector<std::uint32_t>> decodeCocoCountsString(const std::string& counts);
Result<cv::Mat> decodeCocoRle(const std::vector<std::uint32_t>& counts, int height, int width);

// The masks of a COCO-style JSON file for an image of width x height: either a COCO dataset
// ({"images", "annotations", "categories"}) or a plain list of annotations (SAM's automatic mask
// generator). Each annotation's "segmentation" is an RLE ({"size": [h, w], "counts": ...}) or a
// list of polygons ([x1, y1, x2, y2, ...], pixel coordinates). Its name is its own "name" or
// "label" when it has one, else its category's name, else "object_k"; a repeated name gets "_2",
// "_3", ... With several images in the file, the one whose file_name is `imageFile`'s is used.
Result<std::vector<NamedMask>> readCocoMasks(const std::string& path, int width, int height,
                                             const std::string& imageFile);

// An image file as it is (cv::IMREAD_UNCHANGED) or as grey levels; empty when it cannot be read
// or decoded (never an exception).
cv::Mat readMaskImage(const std::string& path, bool grey);

// Every .png in `folder` (sorted by name), each one object: non-zero pixels are the object, the
// file name without .png its name. Each must be width x height.
Result<std::vector<NamedMask>> readMaskFolder(const std::string& folder, int width, int height);

}  // namespace gw::segmentation
