// The one image decoder every reader goes through (image files, compressed images inside
// recordings, live compressed topics), with one set of limits, and the one conversion of a raw
// depth image into metres.
#pragma once

#include "core/result.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>

namespace gw::sensors {

constexpr std::uint64_t kMaxImageBytes = 512ull * 1024 * 1024;
constexpr int kMaxImageSide = 20000;

// OpenCV decodes what it knows (PNG, JPEG, ...); flags as for cv::imread. A file (or bytes) that
// decodes to nothing is corrupt or foreign; `what` names it in errors.
Result<cv::Mat> decodeImageFile(const std::string& path, int flags);
Result<cv::Mat> decodeImageBytes(const std::string& bytes, int flags, const std::string& what);

// CV_32FC1 metres, NaN where there is no reading. A CV_16UC1 image holds raw = metres * scale
// (0 = no reading); a CV_32FC1 image holds metres already (NaN, zero, negative or infinite = no
// reading) and the scale is not applied. Fails when no pixel has a reading.
Result<cv::Mat> depthToMetres(const cv::Mat& raw, double depthScale16U, const std::string& what);

std::string sizeText(const cv::Mat& m);  // "640x480"

}  // namespace gw::sensors
