// RGB-D + LiDAR fusion: the scan fills the depth camera's holes, then the holes around the scan's
// points are densified from them (see fusion.h).
#include "projection/fusion.h"

#include "projection/projection.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gw::projection {
namespace {

constexpr float kNoPoint = std::numeric_limits<float>::quiet_NaN();
constexpr float kNoScanPoint = std::numeric_limits<float>::infinity();

bool finiteScanPoint(const Eigen::Vector3f& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

struct Landed {
  int pixel;  // row * width + col
  int index;  // into the scan
};

}  // namespace

const char* sensorName(PointSensor sensor) {
  switch (sensor) {
    case PointSensor::None: return "none";
    case PointSensor::DepthCamera: return "depth";
    case PointSensor::Lidar: return "lidar";
    case PointSensor::LidarDensified: return "lidar_densified";
  }
  return "none";
}

FusionStats fuseLidarIntoDepth(Frame& frame, const std::vector<Eigen::Vector3f>& cameraPoints, const FusionParams& params) {
  FusionStats stats;
  const Intrinsics& K = frame.K;
  const int W = frame.xyz.cols, H = frame.xyz.rows;
  frame.lidarIndex = cv::Mat(H, W, CV_32S, cv::Scalar(-1));
  const size_t pixels = static_cast<size_t>(W) * static_cast<size_t>(H);
  // Camera z per pixel: the depth camera's where it has a point, else the nearest scan point's.
  std::vector<float> depthZ(pixels, kNoPoint), lidarZ(pixels, kNoScanPoint);
  std::vector<int> lidarAt(pixels, -1);
  for (int v = 0; v < H; ++v) {
    const cv::Vec3f* p = frame.xyz.ptr<cv::Vec3f>(v);
    for (int u = 0; u < W; ++u)
      if (p[u][2] == p[u][2]) {
        depthZ[static_cast<size_t>(v) * static_cast<size_t>(W) + static_cast<size_t>(u)] = p[u][2];
        ++stats.depthPixels;
      }
  }
  std::vector<Landed> landed;
  if (K.valid() && W == K.width && H == K.height) {
    for (size_t i = 0; i < cameraPoints.size(); ++i) {
      const Eigen::Vector3f& pf = cameraPoints[i];
      if (!finiteScanPoint(pf) || !(pf.z() > kMinProjectionDepthM)) continue;
      const double u = K.fx * pf.x() / pf.z() + K.cx, v = K.fy * pf.y() / pf.z() + K.cy;
      const double ru = std::round(u), rv = std::round(v);
      if (!(ru >= 0 && ru < W && rv >= 0 && rv < H)) continue;
      const size_t at = static_cast<size_t>(rv) * static_cast<size_t>(W) + static_cast<size_t>(ru);
      ++stats.landedPoints;
      if (depthZ[at] == depthZ[at]) continue;  // the depth camera has this pixel
      if (lidarAt[at] < 0) landed.push_back({static_cast<int>(at), static_cast<int>(i)});
      if (pf.z() < lidarZ[at]) {  // nearest per pixel: the one the camera sees
        lidarZ[at] = pf.z();
        lidarAt[at] = static_cast<int>(i);
      }
    }
  }
  const int r = std::max(0, params.densifyRadius);
  // A scan point with a much nearer point (either sensor's) in its window is hidden from the
  // camera: the LiDAR, seeing from elsewhere, looked past an edge the camera cannot see past.
  std::vector<Landed> kept;
  kept.reserve(landed.size());
  for (const Landed& l : landed) {
    const int row = l.pixel / W, col = l.pixel % W;
    const float z = lidarZ[static_cast<size_t>(l.pixel)];
    // Metres across the image per pixel at this depth, times the slope allowed.
    const float slopePerPixel = static_cast<float>(params.occlusionSlope * z / K.fx);
    const float gap = static_cast<float>(params.occlusionGapM);
    bool hidden = false;
    const int ro = std::max(0, params.occlusionRadius);
    for (int v = std::max(0, row - ro); v <= std::min(H - 1, row + ro) && !hidden; ++v)
      for (int u = std::max(0, col - ro); u <= std::min(W - 1, col + ro); ++u) {
        const size_t q = static_cast<size_t>(v) * static_cast<size_t>(W) + static_cast<size_t>(u);
        const float other = depthZ[q] == depthZ[q] ? depthZ[q] : lidarZ[q];
        if (!(other < z)) continue;  // farther, the same point, or no point
        const float pixels = std::sqrt(static_cast<float>((v - row) * (v - row) + (u - col) * (u - col)));
        if (z - other > gap + slopePerPixel * pixels) {
          hidden = true;
          break;
        }
      }
    if (hidden) {
      ++stats.occludedPoints;
      continue;
    }
    kept.push_back({l.pixel, lidarAt[static_cast<size_t>(l.pixel)]});
  }
  std::vector<char> isKept(pixels, 0);
  for (const Landed& l : kept) {
    const int row = l.pixel / W, col = l.pixel % W;
    const Eigen::Vector3f& p = cameraPoints[static_cast<size_t>(l.index)];
    frame.xyz.at<cv::Vec3f>(row, col) = cv::Vec3f(p.x(), p.y(), p.z());
    frame.lidarIndex.at<int>(row, col) = l.index;
    isKept[static_cast<size_t>(l.pixel)] = 1;
    ++stats.lidarPixels;
  }
  // Densification: each empty pixel within the radius of kept scan points takes the inverse
  // square distance weighted depth of those on the nearest surface (within surfaceGapM of the
  // nearest of them), with at least two of them; splatted from the scan points, so the cost
  // follows their number rather than the image's.
  if (r > 0 && !kept.empty()) {
    std::vector<float> nearestZ(pixels, kNoScanPoint), weight(pixels, 0.0f), weightedZ(pixels, 0.0f), nearestD2(pixels, kNoScanPoint);
    std::vector<int> count(pixels, 0), seed(pixels, -1);
    const auto emptyAt = [&](size_t q) { return depthZ[q] != depthZ[q] && !isKept[q]; };
    for (const Landed& l : kept) {
      const int row = l.pixel / W, col = l.pixel % W;
      const float z = lidarZ[static_cast<size_t>(l.pixel)];
      for (int v = std::max(0, row - r); v <= std::min(H - 1, row + r); ++v)
        for (int u = std::max(0, col - r); u <= std::min(W - 1, col + r); ++u) {
          const size_t q = static_cast<size_t>(v) * static_cast<size_t>(W) + static_cast<size_t>(u);
          if (emptyAt(q)) nearestZ[q] = std::min(nearestZ[q], z);
        }
    }
    const float gap = static_cast<float>(params.surfaceGapM);
    for (const Landed& l : kept) {
      const int row = l.pixel / W, col = l.pixel % W;
      const float z = lidarZ[static_cast<size_t>(l.pixel)];
      for (int v = std::max(0, row - r); v <= std::min(H - 1, row + r); ++v)
        for (int u = std::max(0, col - r); u <= std::min(W - 1, col + r); ++u) {
          const size_t q = static_cast<size_t>(v) * static_cast<size_t>(W) + static_cast<size_t>(u);
          if (!emptyAt(q) || z > nearestZ[q] + gap) continue;
          const float d2 = static_cast<float>((v - row) * (v - row) + (u - col) * (u - col));
          const float w = 1.0f / d2;  // q != the point's own pixel, so d2 >= 1
          weight[q] += w;
          weightedZ[q] += w * z;
          ++count[q];
          if (d2 < nearestD2[q]) nearestD2[q] = d2, seed[q] = l.index;
        }
    }
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const size_t q = static_cast<size_t>(v) * static_cast<size_t>(W) + static_cast<size_t>(u);
        if (count[q] < 2) continue;
        const double z = static_cast<double>(weightedZ[q] / weight[q]);
        const Eigen::Vector3d p = K.backProject(u, v, z);
        frame.xyz.at<cv::Vec3f>(v, u) = cv::Vec3f(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(z));
        frame.lidarIndex.at<int>(v, u) = densifiedIndex(seed[q]);
        ++stats.densifiedPixels;
      }
  }
  frame.lidarCamera.clear();  // organized: see fusion.h
  return stats;
}

bool isFusedFrame(const Frame& frame) {
  return !frame.fromLidar() && !frame.lidarIndex.empty() && frame.lidarIndex.size() == frame.xyz.size();
}

namespace {

PointSensor sensorOfCode(bool fused, bool lidarFrame, int code) {
  if (!fused) return lidarFrame ? PointSensor::Lidar : PointSensor::DepthCamera;
  return code >= 0 ? PointSensor::Lidar : code == kDepthCameraIndex ? PointSensor::DepthCamera : PointSensor::LidarDensified;
}

}  // namespace

PointSensor sensorAt(const Frame& frame, int u, int v) {
  if (frame.xyz.empty() || !frame.hasPoint(u, v)) return PointSensor::None;
  const bool fused = isFusedFrame(frame);
  return sensorOfCode(fused, frame.fromLidar(), fused ? frame.lidarIndex.at<int>(v, u) : 0);
}

cv::Mat sensorMap(const Frame& frame) {
  cv::Mat out(frame.xyz.rows, frame.xyz.cols, CV_8U, cv::Scalar(0));
  const bool fused = isFusedFrame(frame);
  for (int v = 0; v < frame.xyz.rows; ++v) {
    const cv::Vec3f* p = frame.xyz.ptr<cv::Vec3f>(v);
    std::uint8_t* o = out.ptr<std::uint8_t>(v);
    const int* index = fused ? frame.lidarIndex.ptr<int>(v) : nullptr;
    for (int u = 0; u < frame.xyz.cols; ++u)
      if (p[u][2] == p[u][2])
        o[u] = static_cast<std::uint8_t>(sensorOfCode(fused, frame.fromLidar(), index ? index[u] : 0));
  }
  return out;
}

double sensorSigmaM(PointSensor sensor, double z) {
  switch (sensor) {
    case PointSensor::None: return 0.0;
    case PointSensor::DepthCamera: return 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
    case PointSensor::Lidar: return 0.01;
    case PointSensor::LidarDensified: return 0.015;
  }
  return 0.0;
}

Frame depthOnlyFrame(const Frame& fused) {
  Frame out;
  out.bgr = fused.bgr;
  out.K = fused.K;
  out.cameraToBase = fused.cameraToBase;
  out.timestampS = fused.timestampS;
  out.source = fused.source;
  out.xyz = fused.xyz.clone();
  if (!fused.lidarIndex.empty())
    for (int v = 0; v < out.xyz.rows; ++v) {
      cv::Vec3f* p = out.xyz.ptr<cv::Vec3f>(v);
      const int* index = fused.lidarIndex.ptr<int>(v);
      for (int u = 0; u < out.xyz.cols; ++u)
        if (index[u] != kDepthCameraIndex) p[u] = cv::Vec3f(kNoPoint, kNoPoint, kNoPoint);
    }
  return out;
}

Frame lidarOnlyFrame(const Frame& fused, std::vector<Eigen::Vector3f> cameraPoints) {
  Frame out;
  out.bgr = fused.bgr;
  out.K = fused.K;
  out.cameraToBase = fused.cameraToBase;
  out.timestampS = fused.timestampS;
  out.source = fused.source;
  registerCameraPoints(out, std::move(cameraPoints));
  return out;
}

}  // namespace gw::projection
