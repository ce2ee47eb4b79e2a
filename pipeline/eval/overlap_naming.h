// The cell perceived as a user's would be: the built-in tabletop segmenter on the rendered frame,
// its masks named after the generator's objects by best mask overlap with the generator's label
// image. The names are the one use of the truth before scoring; everything else (how many masks,
// where they lie, what they leave out or merge) is the segmenter's own.
#pragma once

#include "core/result.h"
#include "segmentation/segmentation.h"

#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

namespace gw::eval {

// Each truth object's name goes to the segment that overlaps it most, when at least
// `minShare` of that segment's pixels are the object's; every other segment keeps the
// segmenter's own name ("object_k").
void nameByOverlap(segmentation::Segmentation& segmentation, const cv::Mat& truthLabels,
                   const std::vector<segmentation::ObjectInfo>& truthObjects, double minShare = 0.3);

class OverlapNamedSegmenter : public segmentation::Segmenter {
 public:
  // `labelsPath`: the generator's label image (labels.png, one channel, k = object k).
  OverlapNamedSegmenter(std::unique_ptr<segmentation::Segmenter> inner, std::string labelsPath,
                        std::vector<segmentation::ObjectInfo> truthObjects);
  std::string name() const override { return inner_->name() + "+names-by-overlap"; }
  Result<segmentation::Segmentation> segment(const Frame& frame) override;

 private:
  std::unique_ptr<segmentation::Segmenter> inner_;
  std::string labelsPath_;
  std::vector<segmentation::ObjectInfo> truth_;
};

}  // namespace gw::eval
