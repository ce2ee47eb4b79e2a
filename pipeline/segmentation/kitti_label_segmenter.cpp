#include "core/files.h"
#include "segmentation/segmentation.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

namespace gw::segmentation {
namespace {

struct KittiBox {
  std::string type;
  double left, top, right, bottom;  // pixels
  double depth;                     // z of the 3D box centre, camera frame
};

constexpr int kMaxLabelLines = 10000;

Result<std::vector<KittiBox>> parseLabels(const std::string& path, const std::string& text) {
  std::vector<KittiBox> boxes;
  std::istringstream in(text);
  std::string line;
  int lineNo = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    if (lineNo > kMaxLabelLines) return makeError(path + ": more than 10000 label lines");
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream fields(line);
    KittiBox b;
    double truncated, occluded, alpha, h, w, l, x, y, ry;
    if (!(fields >> b.type >> truncated >> occluded >> alpha >> b.left >> b.top >> b.right >>
          b.bottom >> h >> w >> l >> x >> y >> b.depth >> ry))
      return makeError(path + ":" + std::to_string(lineNo) +
                       ": expected 15 fields (type, truncated, occluded, alpha, 2D box, h w l, x y z, rotation_y)");
    for (double v : {b.left, b.top, b.right, b.bottom, b.depth})
      if (!std::isfinite(v)) return makeError(path + ":" + std::to_string(lineNo) + ": non-finite value");
    if (b.right < b.left || b.bottom < b.top)
      return makeError(path + ":" + std::to_string(lineNo) + ": 2D box has negative size");
    if (b.type != "DontCare") boxes.push_back(b);
  }
  return boxes;
}

}  // namespace

KittiLabelSegmenter::KittiLabelSegmenter(std::string path) : path_(std::move(path)) {}

Result<Segmentation> KittiLabelSegmenter::segment(const Frame& frame) {
  auto text = readFile(path_, 4 * 1024 * 1024);
  if (!text) return Error{text.error()};
  auto boxes = parseLabels(path_, *text);
  if (!boxes) return Error{boxes.error()};
  if (boxes->empty()) return makeError(path_ + ": no labelled object (only DontCare or empty)");
  // Far boxes first, so nearer objects paint over them where boxes overlap.
  std::vector<size_t> order(boxes->size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return (*boxes)[a].depth > (*boxes)[b].depth; });
  Segmentation out;
  out.labels = cv::Mat(frame.height(), frame.width(), CV_32S, cv::Scalar(0));
  std::map<std::string, int> perType;
  for (size_t i = 0; i < boxes->size(); ++i) {
    const auto& b = (*boxes)[i];
    out.objects.push_back({static_cast<int>(i) + 1, b.type + "_" + std::to_string(++perType[b.type]), false});
  }
  const cv::Rect image(0, 0, frame.width(), frame.height());
  // Box corners are clamped to the image before they become pixels: a label file's coordinates
  // can be any finite number (7e11 does not fit an int).
  const auto pixel = [](double v, int size) { return static_cast<int>(std::clamp(v, 0.0, double(size))); };
  for (size_t i : order) {
    const auto& b = (*boxes)[i];
    const cv::Rect box(cv::Point(pixel(std::floor(b.left), frame.width()), pixel(std::floor(b.top), frame.height())),
                       cv::Point(pixel(std::ceil(b.right) + 1, frame.width()),
                                 pixel(std::ceil(b.bottom) + 1, frame.height())));
    out.labels(box & image).setTo(static_cast<int>(i) + 1);
  }
  return out;
}

}  // namespace gw::segmentation
