#include "sensors/rgbd_input.h"

#include "core/files.h"
#include "registration/distortion.h"
#include "registration/projection.h"
#include "sensors/intrinsics_io.h"

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <limits>

namespace gw {
namespace {

constexpr std::uint64_t kMaxImageBytes = 512ull * 1024 * 1024;
constexpr int kMaxImageSide = 20000;

std::string sizeText(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

// OpenCV decodes any extension it knows; a file that decodes to nothing is corrupt or foreign.
Result<cv::Mat> decode(const std::string& path, int flags) {
  if (auto st = checkReadableFile(path, kMaxImageBytes); !st) return Error{st.error()};
  cv::Mat img;
  try {
    img = cv::imread(path, flags);
  } catch (const cv::Exception& e) {
    return makeError(path + ": cannot decode the image (" + e.what() + ")");
  }
  if (img.empty())
    return makeError(path + ": cannot decode as an image (unknown format, or truncated/corrupt)");
  if (img.cols > kMaxImageSide || img.rows > kMaxImageSide)
    return makeError(path + ": image is " + sizeText(img) + ", larger than this reader accepts");
  return img;
}

}  // namespace

Result<cv::Mat> loadColorImage(const std::string& path) { return decode(path, cv::IMREAD_COLOR); }

Result<cv::Mat> loadDepthImage(const std::string& path, double depthScale) {
  auto raw = decode(path, cv::IMREAD_UNCHANGED);
  if (!raw) return raw;
  if (raw->channels() != 1)
    return makeError(path + ": depth image has " + std::to_string(raw->channels()) +
                     " channels, expected one (16-bit or 32-bit float)");
  cv::Mat depth;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  if (raw->depth() == CV_16U) {
    if (!(depthScale > 0) || !std::isfinite(depthScale))
      return makeError(path +
                       ": depth scale must be a positive number (raw units per metre), got " +
                       std::to_string(depthScale));
    raw->convertTo(depth, CV_32F, 1.0 / depthScale);
    depth.setTo(nan, *raw == 0);
  } else if (raw->depth() == CV_32F) {
    depth = *raw;
    depth.setTo(nan, ~(depth > 0));  // also catches NaN: comparisons with NaN are false
    depth.setTo(nan, depth == std::numeric_limits<float>::infinity());
  } else {
    return makeError(path +
                     ": depth image must be 16-bit (raw units) or 32-bit float (metres); "
                     "this one has " +
                     std::to_string(8 * int(raw->elemSize1())) + "-bit samples");
  }
  if (cv::countNonZero(depth == depth) == 0)  // NaN != NaN
    return makeError(path + (raw->depth() == CV_16U
                                 ? ": no valid depth: every pixel is 0 (no reading)"
                                 : ": no valid depth: every pixel is NaN, zero or negative"));
  return depth;
}

Result<Frame> loadRgbd(const std::string& rgbPath, const std::string& depthPath, double depthScale,
                       Intrinsics K) {
  auto bgr = loadColorImage(rgbPath);
  if (!bgr) return Error{bgr.error()};
  auto depth = loadDepthImage(depthPath, depthScale);
  if (!depth) return Error{depth.error()};
  if (bgr->size() != depth->size())
    return makeError(depthPath + ": depth is " + sizeText(*depth) + " but colour " + rgbPath +
                     " is " + sizeText(*bgr) + ": sizes must match");
  if (auto st = fitIntrinsicsToImage(K, bgr->cols, bgr->rows, rgbPath); !st)
    return Error{st.error()};
  if (!K.valid()) return makeError(rgbPath + ": no valid intrinsics given for this RGB-D pair");
  Frame frame;
  frame.bgr = std::move(*bgr);
  undistortImages(frame.bgr, &*depth, K);  // a distorted camera: images made pinhole first
  frame.xyz = backProjectDepth(*depth, K);
  frame.K = K;
  frame.source = rgbPath + " + " + depthPath;
  return frame;
}

}  // namespace gw
