#include "common/colormap.h"
#include "document/colour_scale.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>

namespace gw::ui {
QColor scaleColor(double t) {
  unsigned char rgb[3];
  document::scaleRgb(t, rgb);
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
