// One image decoder and one depth conversion for every reader (see the header).
#include "sensors/image_decode.h"

#include "core/files.h"
#include "core/numbers.h"

#include "core/image_codecs.h"
#include "core/image_precheck.h"

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <limits>
#include <vector>

namespace gw::sensors {
namespace {

Result<cv::Mat> checked(cv::Mat img, const std::string& what) {
  if (img.empty())
    return makeError(what + ": cannot decode as an image (unknown format, or truncated/corrupt)");
  if (img.cols > kMaxImageSide || img.rows > kMaxImageSide)
    return makeError(what + ": image is " + sizeText(img) + ", larger than this reader accepts");
  return img;
}

}  // namespace

std::string sizeText(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

Result<cv::Mat> decodeImageFile(const std::string& path, int flags) {
  if (auto st = checkReadableFile(path, kMaxImageBytes); !st) return Error{st.error()};
  if (auto why = gw::image::precheckImageFile(path); !why.empty()) return makeError(path + ": " + why);
  try {
    return checked(gw::image::imread(path, flags), path);
  } catch (const cv::Exception& e) {
    return makeError(path + ": cannot decode the image (" + e.what() + ")");
  }
}

Result<cv::Mat> decodeImageBytes(const std::string& bytes, int flags, const std::string& what) {
  if (bytes.empty()) return makeError(what + ": the compressed image is empty");
  if (bytes.size() > kMaxImageBytes)
    return makeError(what + ": the compressed image is larger than this reader accepts");
  if (auto why = gw::image::precheckImageBytes(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size());
      !why.empty())
    return makeError(what + ": " + why);
  try {
    const cv::Mat buffer(1, int(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
    return checked(gw::image::imdecode(buffer, flags), what);
  } catch (const cv::Exception& e) {
    return makeError(what + ": cannot decode the image (" + e.what() + ")");
  }
}

Result<cv::Mat> depthToMetres(const cv::Mat& raw, double depthScale16U, const std::string& what) {
  if (raw.channels() != 1)
    return makeError(what + ": depth image has " + std::to_string(raw.channels()) +
                     " channels, expected one (16-bit or 32-bit float)");
  cv::Mat depth;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  if (raw.depth() == CV_16U) {
    if (!(depthScale16U > 0) || !std::isfinite(depthScale16U))
      return makeError(what + ": depth scale must be a positive number (raw units per metre), got " +
                       formatGeneral(depthScale16U));
    raw.convertTo(depth, CV_32F, 1.0 / depthScale16U);
    depth.setTo(nan, raw == 0);
  } else if (raw.depth() == CV_32F) {
    depth = raw.clone();
    depth.setTo(nan, ~(depth > 0));  // also catches NaN: comparisons with NaN are false
    depth.setTo(nan, depth == std::numeric_limits<float>::infinity());
  } else {
    return makeError(what +
                     ": depth image must be 16-bit (raw units) or 32-bit float (metres); "
                     "this one has " +
                     std::to_string(8 * int(raw.elemSize1())) + "-bit samples");
  }
  if (cv::countNonZero(depth == depth) == 0)  // NaN != NaN
    return makeError(what + (raw.depth() == CV_16U
                                 ? ": no valid depth: every pixel is 0 (no reading)"
                                 : ": no valid depth: every pixel is NaN, zero or negative"));
  return depth;
}

}  // namespace gw::sensors
