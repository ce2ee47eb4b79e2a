#include "sensors/rgbd_input.h"

#include "projection/distortion.h"
#include "projection/projection.h"
#include "sensors/image_decode.h"
#include "sensors/intrinsics_io.h"

#include <opencv2/imgcodecs.hpp>


namespace gw::sensors {

Result<cv::Mat> loadColorImage(const std::string& path) {
  return decodeImageFile(path, cv::IMREAD_COLOR);
}

Result<cv::Mat> loadDepthImage(const std::string& path, double depthScale) {
  auto raw = decodeImageFile(path, cv::IMREAD_UNCHANGED);
  if (!raw) return raw;
  return depthToMetres(*raw, depthScale, path);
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
  projection::undistortImages(frame.bgr, &*depth, K);  // a distorted camera: images made pinhole first
  frame.xyz = projection::backProjectDepth(*depth, K);
  frame.K = K;
  frame.source = rgbPath + " + " + depthPath;
  return frame;
}

}  // namespace gw::sensors
