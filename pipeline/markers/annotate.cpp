// Drawing of the prompt images: red markers with non-overlapping labels, and the heatmap.
#include "markers/markers.h"
#include "core/numbers.h"

#include <opencv2/imgproc.hpp>

#include <cmath>

namespace gw::markers {
namespace {

const cv::Scalar kRed(0, 0, 230);
const cv::Scalar kWhite(255, 255, 255);
const cv::Scalar kBlack(0, 0, 0);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

double fontScaleFor(const cv::Mat& image) { return std::max(0.45, image.cols / 1400.0); }

bool overlapsAny(const cv::Rect& r, const std::vector<cv::Rect>& placed) {
  for (const auto& p : placed)
    if ((r & p).area() > 0) return true;
  return false;
}

// Where a label box of `size` goes for a marker at `at`: the first of a ring of offsets, growing
// outwards, that stays inside the image and clear of every box placed so far (and of every marker).
cv::Rect placeLabel(cv::Point at, cv::Size size, const cv::Rect& image,
                    const std::vector<cv::Rect>& placed) {
  const int gap = 10;
  for (int ring = 0; ring < 12; ++ring) {
    const int reach = gap + ring * (size.height + 4);
    const cv::Point offsets[] = {
        {gap, -reach - size.height}, {-gap - size.width, -reach - size.height},
        {gap, reach},                {-gap - size.width, reach},
        {gap + ring * 12, -size.height / 2}, {-gap - size.width - ring * 12, -size.height / 2}};
    for (const cv::Point& o : offsets) {
      const cv::Rect r(at + o, size);
      if ((r & image) == r && !overlapsAny(r, placed)) return r;
    }
  }
  // No free place: clamp the first choice into the image; overlap is then unavoidable.
  cv::Rect r(at + cv::Point(gap, -gap - size.height), size);
  r.x = std::clamp(r.x, 0, std::max(0, image.width - r.width));
  r.y = std::clamp(r.y, 0, std::max(0, image.height - r.height));
  return r;
}

cv::Point nearestPointOf(const cv::Rect& r, cv::Point p) {
  return {std::clamp(p.x, r.x, r.x + r.width - 1), std::clamp(p.y, r.y, r.y + r.height - 1)};
}

}  // namespace

cv::Mat renderAnnotatedImage(const Frame& frame, const std::vector<ObjectMarker>& markers,
                             std::vector<cv::Rect>* labelBoxes) {
  cv::Mat out = frame.bgr.clone();
  const double scale = fontScaleFor(out);
  const int thickness = scale > 0.8 ? 2 : 1;
  const int radius = std::max(5, out.cols / 120);
  const cv::Rect image(0, 0, out.cols, out.rows);

  // Markers count as taken space so that no label hides one.
  std::vector<cv::Rect> placed;
  for (const auto& m : markers)
    if (m.hasMarker())
      placed.emplace_back(m.marker().px - cv::Point(radius + 2, radius + 2),
                          cv::Size(2 * radius + 5, 2 * radius + 5));
  std::vector<cv::Rect> boxes;
  for (const auto& m : markers) {
    if (!m.hasMarker()) continue;
    const std::string text = markerLabel(m);
    int baseline = 0;
    const cv::Size textSize = cv::getTextSize(text, kFont, scale, thickness, &baseline);
    const cv::Size box(textSize.width + 8, textSize.height + baseline + 8);
    const cv::Rect r = placeLabel(m.marker().px, box, image, placed);
    placed.push_back(r);
    boxes.push_back(r);
    cv::line(out, m.marker().px, nearestPointOf(r, m.marker().px), kWhite, 3, cv::LINE_AA);
    cv::line(out, m.marker().px, nearestPointOf(r, m.marker().px), kRed, 1, cv::LINE_AA);
    cv::rectangle(out, r, kWhite, cv::FILLED);
    cv::rectangle(out, r, kRed, 1);
    cv::putText(out, text, cv::Point(r.x + 4, r.y + 4 + textSize.height), kFont, scale, kBlack,
                thickness, cv::LINE_AA);
  }
  for (const auto& m : markers) {
    if (!m.hasMarker()) continue;
    cv::circle(out, m.marker().px, radius + 2, kWhite, cv::FILLED, cv::LINE_AA);
    cv::circle(out, m.marker().px, radius, kRed, cv::FILLED, cv::LINE_AA);
  }
  if (labelBoxes) *labelBoxes = boxes;
  return out;
}

cv::Mat renderConfidenceHeatmap(const Frame& frame, const confidence::ConfidenceMap& confidence) {
  cv::Mat grey, dimmed;
  cv::cvtColor(frame.bgr, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(grey, dimmed, cv::COLOR_GRAY2BGR);
  dimmed *= 0.4;
  cv::Mat level(frame.height(), frame.width(), CV_8U, cv::Scalar(0));
  cv::Mat valid(frame.height(), frame.width(), CV_8U, cv::Scalar(0));
  for (int v = 0; v < frame.height(); ++v) {
    const double* c = confidence.confidence.ptr<double>(v);
    for (int u = 0; u < frame.width(); ++u) {
      if (std::isnan(c[u])) continue;
      level.at<uchar>(v, u) = cv::saturate_cast<uchar>(std::clamp(c[u], 0.0, 1.0) * 255.0);
      valid.at<uchar>(v, u) = 255;
    }
  }
  cv::Mat coloured;
  cv::applyColorMap(level, coloured, cv::COLORMAP_TURBO);
  if (frame.fromLidar()) {
    // A scan covers few pixels: draw each point as a small disc so the map stays readable.
    for (int v = 0; v < frame.height(); ++v)
      for (int u = 0; u < frame.width(); ++u)
        if (valid.at<uchar>(v, u)) {
          const cv::Vec3b c = coloured.at<cv::Vec3b>(v, u);
          cv::circle(dimmed, cv::Point(u, v), 2, cv::Scalar(c[0], c[1], c[2]), cv::FILLED);
        }
  } else {
    coloured.copyTo(dimmed, valid);
  }

  const int barWidth = std::max(70, frame.width() / 9);
  cv::Mat out(frame.height(), frame.width() + barWidth, CV_8UC3, cv::Scalar(40, 40, 40));
  dimmed.copyTo(out(cv::Rect(0, 0, frame.width(), frame.height())));
  const int top = 24, bottom = frame.height() - 24, x0 = frame.width() + 12, x1 = x0 + 18;
  if (bottom - top < 8) return out;  // a frame under 56 px tall has no room for the bar's ramp
  cv::Mat ramp(bottom - top, 1, CV_8U);
  for (int i = 0; i < ramp.rows; ++i)
    ramp.at<uchar>(i) = cv::saturate_cast<uchar>(255.0 * (ramp.rows - 1 - i) / std::max(1, ramp.rows - 1));
  cv::Mat rampColour;
  cv::applyColorMap(ramp, rampColour, cv::COLORMAP_TURBO);
  cv::resize(rampColour, rampColour, cv::Size(x1 - x0, ramp.rows), 0, 0, cv::INTER_NEAREST);
  rampColour.copyTo(out(cv::Rect(x0, top, x1 - x0, ramp.rows)));
  const double scale = 0.45;
  for (double tick : {0.0, 0.25, 0.5, 0.75, 1.0}) {
    const int y = bottom - 1 - static_cast<int>(std::lround(tick * (ramp.rows - 1)));
    cv::line(out, cv::Point(x1, y), cv::Point(x1 + 4, y), kWhite, 1);
    cv::putText(out, formatFixed(tick, 2), cv::Point(x1 + 7, y + 5), kFont, scale, kWhite, 1, cv::LINE_AA);
  }
  cv::putText(out, "C", cv::Point(x0 + 2, top - 8), kFont, 0.55, kWhite, 1, cv::LINE_AA);
  return out;
}

}  // namespace gw::markers
