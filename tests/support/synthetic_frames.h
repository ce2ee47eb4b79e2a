// Test helpers for the perception stages: synthetic organized frames with known geometry, a
// label image builder, and the shared data folder. Header-only so every test folder can use it.
#pragma once

#include "core/frame.h"
#include "segmentation/segmentation.h"

#include <functional>
#include <limits>
#include <string>

namespace gw::test {

inline std::string sharedData(const std::string& relative) {
  return std::string(GW_DATA_DIR) + "/" + relative;
}

// A frame of `width` x `height` whose pixel (u, v) sees depth(u, v) metres (NaN = no point),
// back-projected with fx = fy = 500 and the principal point at the centre.
inline Frame syntheticFrame(int width, int height, const std::function<double(int, int)>& depth) {
  Frame f;
  f.K = Intrinsics{500, 500, (width - 1) / 2.0, (height - 1) / 2.0, width, height};
  f.bgr = cv::Mat(height, width, CV_8UC3, cv::Scalar(90, 120, 150));
  f.xyz = cv::Mat(height, width, CV_32FC3);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const double z = depth(u, v);
      if (!(z > 0)) {
        f.xyz.at<cv::Vec3f>(v, u) = cv::Vec3f(nan, nan, nan);
        continue;
      }
      const Eigen::Vector3d p = f.K.backProject(u, v, z);
      f.xyz.at<cv::Vec3f>(v, u) = cv::Vec3f(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                            static_cast<float>(p.z()));
    }
  f.source = "synthetic";
  return f;
}

// A segmentation whose object k covers the pixels where inObject(u, v) == k.
inline segmentation::Segmentation syntheticSegmentation(int width, int height, int objects,
                                          const std::function<int(int, int)>& inObject) {
  segmentation::Segmentation s;
  s.labels = cv::Mat(height, width, CV_32S, cv::Scalar(0));
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) s.labels.at<int>(v, u) = inObject(u, v);
  for (int k = 1; k <= objects; ++k) s.objects.push_back({k, "object_" + std::to_string(k), false});
  return s;
}

}  // namespace gw::test
