// Colour + depth image pairs (TUM, Redwood, any 16-bit or float depth) read through OpenCV and
// registered into a Frame by back-projecting every depth pixel with the pinhole intrinsics.
#pragma once

#include "core/frame.h"
#include "core/result.h"

#include <opencv2/core.hpp>

#include <string>

namespace gw::sensors {

// Any image OpenCV decodes (PNG, JPEG, ...), as CV_8UC3 BGR.
Result<cv::Mat> loadColorImage(const std::string& path);

// Metric depth as CV_32FC1 metres, NaN where there is no reading. A 16-bit image holds
// raw = metres * depthScale (0 = no reading: TUM 5000, Redwood 1000); a 32-bit float image holds
// metres already and depthScale is not applied. Fails when no pixel has a reading.
Result<cv::Mat> loadDepthImage(const std::string& path, double depthScale);

// Colour and depth must be the same size; K's width and height are taken from the images (and,
// when K already has them, must agree).
Result<Frame> loadRgbd(const std::string& rgbPath, const std::string& depthPath, double depthScale,
                       Intrinsics K);

}  // namespace gw::sensors
