// Colour scales shared by the 2D and 3D views (confidence, depth, height) and the conversion of
// OpenCV images into QImages.
#pragma once

#include <QColor>
#include <QImage>
#include <opencv2/core.hpp>

namespace gw::ui {

// A perceptually ordered scale (turbo-like): 0 dark blue, 0.5 green, 1 dark red. Clamped.
QColor scaleColor(double t);
// The same as RGB bytes, for VTK arrays.
void scaleRgb(double t, unsigned char rgb[3]);

// CV_8UC3 BGR -> QImage RGB888 (a deep copy); an empty or unsupported Mat gives a null QImage.
QImage toQImage(const cv::Mat& bgr);

// A vertical colour bar (0 at the bottom, 1 at the top) of the given size.
QImage colourBar(int width, int height);

}  // namespace gw::ui
