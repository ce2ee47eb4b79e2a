// Colour scales shared by the 2D and 3D views (confidence, depth, height) and the conversion of
// OpenCV images into QImages.
#pragma once

#include <QColor>
#include <QImage>
#include <opencv2/core.hpp>

namespace gw::ui {

// The perceptually ordered scale of document/colour_scale.h as a QColor. Clamped.
QColor scaleColor(double t);

// CV_8UC3 BGR -> QImage RGB888 (a deep copy); an empty or unsupported Mat gives a null QImage.
QImage toQImage(const cv::Mat& bgr);

// A vertical colour bar (0 at the bottom, 1 at the top) of the given size.
QImage colourBar(int width, int height);

}  // namespace gw::ui
