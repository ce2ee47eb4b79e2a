#include "projection/lookup.h"

#include <cmath>
#include <limits>

namespace gw::projection {
namespace {

bool inside(const Frame& frame, int u, int v) {
  return !frame.xyz.empty() && u >= 0 && v >= 0 && u < frame.xyz.cols && v < frame.xyz.rows;
}

}  // namespace

std::optional<Eigen::Vector3d> pointInCamera(const Frame& frame, int u, int v) {
  if (!inside(frame, u, v) || !frame.hasPoint(u, v)) return std::nullopt;
  return frame.pointCamera(u, v);
}

std::optional<Eigen::Vector3d> pointInBase(const Frame& frame, int u, int v) {
  if (!inside(frame, u, v) || !frame.hasPoint(u, v)) return std::nullopt;
  return frame.pointBase(u, v);
}

std::optional<PixelPoint> nearestPoint(const Frame& frame, double u, double v, int radiusPx) {
  if (frame.xyz.empty() || radiusPx < 0 || !std::isfinite(u) || !std::isfinite(v))
    return std::nullopt;
  const int cu = static_cast<int>(std::lround(u)), cv_ = static_cast<int>(std::lround(v));
  const int v0 = std::max(0, cv_ - radiusPx), v1 = std::min(frame.xyz.rows - 1, cv_ + radiusPx);
  const int u0 = std::max(0, cu - radiusPx), u1 = std::min(frame.xyz.cols - 1, cu + radiusPx);
  double best = std::numeric_limits<double>::infinity();
  std::optional<PixelPoint> found;
  for (int y = v0; y <= v1; ++y) {
    for (int x = u0; x <= u1; ++x) {
      if (!frame.hasPoint(x, y)) continue;
      const double d2 = (x - u) * (x - u) + (y - v) * (y - v);
      if (d2 > double(radiusPx) * radiusPx || d2 >= best) continue;
      best = d2;
      found = PixelPoint{x, y, frame.pointCamera(x, y), frame.pointBase(x, y)};
    }
  }
  return found;
}

int validPointCount(const Frame& frame) {
  int n = 0;
  for (int y = 0; y < frame.xyz.rows; ++y)
    for (int x = 0; x < frame.xyz.cols; ++x) n += frame.hasPoint(x, y) ? 1 : 0;
  return n;
}

}  // namespace gw::projection
