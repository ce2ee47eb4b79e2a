#include "eval/overlap_naming.h"

#include "core/image_codecs.h"

#include <opencv2/imgcodecs.hpp>

#include <map>

namespace gw::eval {

void nameByOverlap(segmentation::Segmentation& s, const cv::Mat& truthLabels,
                   const std::vector<segmentation::ObjectInfo>& truthObjects, double minShare) {
  if (s.labels.empty() || truthLabels.size() != s.labels.size()) return;
  cv::Mat truth;
  truthLabels.convertTo(truth, CV_32S);
  const std::size_t n = s.objects.size();
  std::vector<std::map<int, long>> overlap(n);
  std::vector<long> size(n, 0);
  for (int r = 0; r < s.labels.rows; ++r) {
    const int* seg = s.labels.ptr<int>(r);
    const int* tr = truth.ptr<int>(r);
    for (int c = 0; c < s.labels.cols; ++c) {
      if (seg[c] <= 0 || static_cast<std::size_t>(seg[c]) > n) continue;
      ++size[static_cast<std::size_t>(seg[c] - 1)];
      if (tr[c] > 0) ++overlap[static_cast<std::size_t>(seg[c] - 1)][tr[c]];
    }
  }
  for (const auto& object : truthObjects) {
    long best = 0;
    int winner = -1;
    for (std::size_t k = 0; k < n; ++k) {
      const auto it = overlap[k].find(object.label);
      if (it == overlap[k].end() || it->second < minShare * static_cast<double>(size[k])) continue;
      if (it->second > best) best = it->second, winner = static_cast<int>(k);
    }
    if (winner < 0) continue;
    auto& named = s.objects[static_cast<std::size_t>(winner)];
    named.name = object.name;
    named.fragile = object.fragile;
  }
}

OverlapNamedSegmenter::OverlapNamedSegmenter(std::unique_ptr<segmentation::Segmenter> inner, std::string labelsPath,
                                             std::vector<segmentation::ObjectInfo> truthObjects)
    : inner_(std::move(inner)), labelsPath_(std::move(labelsPath)), truth_(std::move(truthObjects)) {}

Result<segmentation::Segmentation> OverlapNamedSegmenter::segment(const Frame& frame) {
  auto s = inner_->segment(frame);
  if (!s) return s;
  cv::Mat labels;
  try {
    labels = gw::image::imread(labelsPath_, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return makeError(labelsPath_ + ": could not read the label image: " + e.what());
  }
  if (labels.empty() || labels.channels() != 1)
    return makeError(labelsPath_ + ": not a one-channel label image");
  if (labels.size() != s->labels.size())
    return makeError(labelsPath_ + ": the label image is " + std::to_string(labels.cols) + "x" + std::to_string(labels.rows) +
                     ", the frame " + std::to_string(s->labels.cols) + "x" + std::to_string(s->labels.rows));
  nameByOverlap(*s, labels, truth_);
  return s;
}

}  // namespace gw::eval
