#include "common/colormap.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>

namespace gw::ui {
namespace {

// Control points of the scale, evenly spaced over [0, 1].
constexpr std::array<std::array<double, 3>, 9> kStops{{{48, 18, 59},
                                                       {65, 105, 225},
                                                       {30, 170, 240},
                                                       {40, 210, 150},
                                                       {120, 230, 60},
                                                       {210, 220, 40},
                                                       {250, 160, 30},
                                                       {225, 75, 20},
                                                       {122, 4, 3}}};

}  // namespace

void scaleRgb(double t, unsigned char rgb[3]) {
  if (!std::isfinite(t)) t = 0;
  t = std::clamp(t, 0.0, 1.0) * static_cast<double>(kStops.size() - 1);
  const auto i = std::min(static_cast<std::size_t>(t), kStops.size() - 2);
  const double f = t - static_cast<double>(i);
  for (std::size_t c = 0; c < 3; ++c)
    rgb[c] = static_cast<unsigned char>(std::lround(kStops[i][c] * (1 - f) + kStops[i + 1][c] * f));
}

QColor scaleColor(double t) {
  unsigned char rgb[3];
  scaleRgb(t, rgb);
  return QColor(rgb[0], rgb[1], rgb[2]);
}

QImage toQImage(const cv::Mat& bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3) return {};
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  QImage view(rgb.data, rgb.cols, rgb.rows, static_cast<qsizetype>(rgb.step), QImage::Format_RGB888);
  return view.copy();
}

QImage colourBar(int width, int height) {
  QImage bar(std::max(1, width), std::max(2, height), QImage::Format_RGB32);
  for (int y = 0; y < bar.height(); ++y) {
    const QRgb c = scaleColor(1.0 - static_cast<double>(y) / (bar.height() - 1)).rgb();
    for (int x = 0; x < bar.width(); ++x) bar.setPixel(x, y, c);
  }
  return bar;
}

}  // namespace gw::ui
