#include "core/files.h"
#include "segmentation/segmentation.h"

#include <opencv2/imgcodecs.hpp>

#include <map>

namespace gw {
namespace {
constexpr int kMaxLabels = 1000;  // more distinct labels than this is not an object mask
}

MaskFileSegmenter::MaskFileSegmenter(std::string path, ObjectNaming naming)
    : path_(std::move(path)), naming_(std::move(naming)) {}

Result<Segmentation> MaskFileSegmenter::segment(const Frame& frame) {
  if (auto st = checkReadableFile(path_); !st) return Error{st.error()};
  cv::Mat raw;
  try {
    raw = cv::imread(path_, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    raw.release();
  }
  if (raw.empty()) return makeError(path_ + ": not a readable image (expected a PNG label image)");
  if (raw.channels() != 1)
    return makeError(path_ + ": label image must have one channel, it has " +
                     std::to_string(raw.channels()));
  if (raw.depth() != CV_8U && raw.depth() != CV_16U)
    return makeError(path_ + ": label image must be 8- or 16-bit");
  if (raw.cols != frame.width() || raw.rows != frame.height())
    return makeError(path_ + ": label image is " + std::to_string(raw.cols) + "x" +
                     std::to_string(raw.rows) + " but the frame is " +
                     std::to_string(frame.width()) + "x" + std::to_string(frame.height()));
  cv::Mat labels;
  raw.convertTo(labels, CV_32S);

  // Renumber the labels present to 1..K in increasing order; names follow the file's labels.
  std::map<int, int> renumber;
  for (int v = 0; v < labels.rows; ++v) {
    const int* row = labels.ptr<int>(v);
    for (int u = 0; u < labels.cols; ++u)
      if (row[u] > 0) renumber.emplace(row[u], 0);
  }
  if (renumber.empty()) return makeError(path_ + ": label image has no object (all pixels are 0)");
  if (renumber.size() > kMaxLabels)
    return makeError(path_ + ": label image has " + std::to_string(renumber.size()) +
                     " distinct labels, more than " + std::to_string(kMaxLabels));
  Segmentation out;
  for (auto& [fileLabel, k] : renumber) {
    k = static_cast<int>(out.objects.size()) + 1;
    ObjectInfo info = naming_.infoFor(fileLabel);
    info.label = k;
    out.objects.push_back(info);
  }
  for (int v = 0; v < labels.rows; ++v) {
    int* row = labels.ptr<int>(v);
    for (int u = 0; u < labels.cols; ++u)
      if (row[u] > 0) row[u] = renumber[row[u]];
  }
  out.labels = labels;
  return out;
}

}  // namespace gw
