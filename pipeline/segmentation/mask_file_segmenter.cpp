// Masks from files: a label image, a COCO-style JSON file or a folder of one PNG per object.
#include "core/files.h"
#include "segmentation/mask_formats.h"
#include "segmentation/segmentation.h"


#include <algorithm>
#include <filesystem>
#include <map>
#include <numeric>

namespace gw::segmentation {
namespace {
constexpr int kMaxLabels = 1000;  // more distinct labels than this is not an object mask

bool endsWithJson(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".json";
}

// The image file a frame came from ("a.png + b.png" -> "a.png"), to pick it in a COCO file.
std::string imageFileOf(const Frame& frame) { return frame.source.substr(0, frame.source.find(" + ")); }

// Named masks -> labels 1..K in file order. Where masks overlap, the smaller one wins (it is
// usually the object in front of, or lying on, the larger). A scene file's entry for label k
// replaces the name and sets fragile.
Segmentation fromNamedMasks(const std::vector<NamedMask>& masks, const ObjectNaming& naming, cv::Size size) {
  Segmentation out;
  out.labels = cv::Mat(size, CV_32S, cv::Scalar(0));
  std::vector<size_t> order(masks.size());
  std::iota(order.begin(), order.end(), 0);
  std::vector<int> area;
  for (const auto& m : masks) area.push_back(cv::countNonZero(m.mask));
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return area[a] > area[b]; });
  for (size_t i : order) out.labels.setTo(cv::Scalar(static_cast<int>(i) + 1), masks[i].mask);
  for (size_t i = 0; i < masks.size(); ++i) {
    const int k = static_cast<int>(i) + 1;
    ObjectInfo info{k, masks[i].name, false};
    for (const auto& known : naming.known)
      if (known.label == k) info = {k, known.name, known.fragile};
    out.objects.push_back(info);
  }
  return out;
}

}  // namespace

MaskFileSegmenter::MaskFileSegmenter(std::string path, ObjectNaming naming)
    : path_(std::move(path)), naming_(std::move(naming)) {}

Result<Segmentation> MaskFileSegmenter::segment(const Frame& frame) {
  std::error_code ec;
  const bool folder = std::filesystem::is_directory(path_, ec);
  if (folder || endsWithJson(path_)) {
    auto masks = folder ? readMaskFolder(path_, frame.width(), frame.height())
                        : readCocoMasks(path_, frame.width(), frame.height(), imageFileOf(frame));
    if (!masks) return Error{masks.error()};
    return fromNamedMasks(*masks, naming_, frame.bgr.size());
  }
  if (auto st = checkReadableFile(path_); !st) return Error{st.error()};
  const cv::Mat raw = readMaskImage(path_, false);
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

}  // namespace gw::segmentation
