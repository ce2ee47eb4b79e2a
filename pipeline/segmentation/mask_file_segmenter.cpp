// Masks from files: a label image, a COCO-style JSON file or a folder of one PNG per object.
#include "core/files.h"
#include "core/image_precheck.h"
#include "core/text.h"
#include "preprocess/preprocess.h"
#include "segmentation/mask_formats.h"
#include "segmentation/segmentation.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>
#include <optional>

namespace gw::segmentation {
namespace {
constexpr int kMaxLabels = 1000;  // more distinct labels than this is not an object mask

bool endsWithJson(const std::string& path) {
  return lower(std::filesystem::path(path).extension().string()) == ".json";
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

// The masks of `path`, the object names of `naming`.
Result<Segmentation> readMasks(const std::string& path, const ObjectNaming& naming, const Frame& frame) {
  std::error_code ec;
  const bool folder = std::filesystem::is_directory(path, ec);
  if (folder || endsWithJson(path)) {
    auto masks = folder ? readMaskFolder(path, frame.width(), frame.height())
                        : readCocoMasks(path, frame.width(), frame.height(), imageFileOf(frame));
    if (!masks) return Error{masks.error()};
    return fromNamedMasks(*masks, naming, frame.bgr.size());
  }
  if (auto st = checkReadableFile(path); !st) return Error{st.error()};
  if (auto why = gw::image::precheckImageFile(path); !why.empty()) return makeError(path + ": " + why);
  const cv::Mat raw = readMaskImage(path, false);
  if (raw.empty()) return makeError(path + ": not a readable image (expected a PNG label image)");
  if (raw.channels() != 1)
    return makeError(path + ": label image must have one channel, it has " +
                     std::to_string(raw.channels()));
  if (raw.depth() != CV_8U && raw.depth() != CV_16U)
    return makeError(path + ": label image must be 8- or 16-bit");
  if (raw.cols != frame.width() || raw.rows != frame.height())
    return makeError(path + ": label image is " + std::to_string(raw.cols) + "x" +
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
  if (renumber.empty()) return makeError(path + ": label image has no object (all pixels are 0)");
  if (renumber.size() > kMaxLabels)
    return makeError(path + ": label image has " + std::to_string(renumber.size()) +
                     " distinct labels, more than " + std::to_string(kMaxLabels));
  Segmentation out;
  for (auto& [fileLabel, k] : renumber) {
    k = static_cast<int>(out.objects.size()) + 1;
    ObjectInfo info = naming.infoFor(fileLabel);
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

// The plane the masked objects stand on, for an organized frame: RANSAC through the points no mask
// covers (every 4th pixel), kept only when the objects stand on it: at least half of them reach
// down to within 4 cm of it (their lowest twentieth of points) from the camera's side. A wall or
// floor behind the objects is no support; then the scene has none, as before.
std::optional<Eigen::Vector4d> supportUnder(const Frame& frame, const Segmentation& seg) {
  if (frame.fromLidar() || frame.xyz.empty() || seg.labels.size() != frame.xyz.size()) return std::nullopt;
  constexpr int kStride = 4;
  auto background = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  std::map<int, std::vector<Eigen::Vector3d>> objects;
  for (int v = 0; v < frame.height(); v += kStride) {
    const cv::Vec3f* row = frame.xyz.ptr<cv::Vec3f>(v);
    const int* label = seg.labels.ptr<int>(v);
    for (int u = 0; u < frame.width(); u += kStride) {
      const cv::Vec3f& p = row[u];
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]) || p[2] <= 0) continue;
      if (label[u] > 0) objects[label[u]].emplace_back(p[0], p[1], p[2]);
      else background->push_back(pcl::PointXYZ(p[0], p[1], p[2]));
    }
  }
  if (background->size() < 200 || objects.empty()) return std::nullopt;
  pcl::Indices inliers;
  constexpr double kPlaneDistanceM = 0.015, kReachM = 0.04;
  auto plane = preprocess::fitSupportPlane(background, kPlaneDistanceM, inliers, 100, 4);
  if (!plane) return std::nullopt;
  size_t standing = 0;
  for (auto& [label, points] : objects) {
    std::vector<double> h;
    for (const auto& p : points) h.push_back(plane->head<3>().dot(p) + (*plane)[3]);
    const size_t k = h.size() / 20;
    std::nth_element(h.begin(), h.begin() + static_cast<std::ptrdiff_t>(k), h.end());
    if (h[k] > -kPlaneDistanceM && h[k] < kReachM) ++standing;
  }
  if (2 * standing < objects.size()) return std::nullopt;
  return *plane;
}

}  // namespace

MaskFileSegmenter::MaskFileSegmenter(std::string path, ObjectNaming naming)
    : path_(std::move(path)), naming_(std::move(naming)) {}

Result<Segmentation> MaskFileSegmenter::segment(const Frame& frame) {
  auto out = readMasks(path_, naming_, frame);
  if (out) out->tablePlaneCamera = supportUnder(frame, *out);
  return out;
}

}  // namespace gw::segmentation
