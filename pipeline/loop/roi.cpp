#include "loop/roi.h"

#include "core/json_geometry.h"

#include <cmath>

namespace gw::loop {

RoiPoint mapRoi(const Eigen::Vector2d& px, const plan::Scene& scene, double radiusPx) {
  RoiPoint best;
  best.requestedPx = px;
  best.radiusPx = radiusPx;
  auto consider = [&](const Eigen::Vector2d& p, const Eigen::Vector3d& base, double confidence,
                      const std::string& object) {
    const double d = (p - px).norm();
    if (!(d <= radiusPx) || !base.allFinite()) return;
    const bool better = !best.measured || confidence > best.confidence ||
                        (confidence == best.confidence && d < best.distancePx);
    if (!better) return;
    best.measured = true;
    best.px = p;
    best.base = base;
    best.confidence = confidence;
    best.object = object;
    best.distancePx = d;
  };
  for (const auto& o : scene.objects) {
    consider(o.markerPx, o.marker, o.confidence, o.name);
    for (const auto& c : o.candidates) consider(c.px, c.base, c.confidence, o.name);
  }
  return best;
}

nlohmann::json RoiPoint::toJson() const {
  nlohmann::json j = {{"requested_px", {requestedPx.x(), requestedPx.y()}},
                      {"radius_px", radiusPx},
                      {"measured", measured}};
  if (measured) {
    j["px"] = {px.x(), px.y()};
    j["base"] = gw::toJson(base, 4);
    j["confidence"] = std::round(confidence * 1000) / 1000;
    j["object"] = object;
    j["distance_px"] = std::round(distancePx * 10) / 10;
  }
  return j;
}

}  // namespace gw::loop
