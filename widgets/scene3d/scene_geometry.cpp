#include "scene3d/scene_geometry.h"

#include "common/colormap.h"

#include <algorithm>
#include <cmath>

namespace gw::ui {

CloudPoints cloudPoints(const SceneState& scene, std::size_t maxPoints) {
  CloudPoints out;
  const Frame& f = scene.frame();
  const cv::Mat& conf = scene.perception().confidence.confidence;
  const bool hasConf = !conf.empty() && conf.rows == f.height() && conf.cols == f.width();
  std::size_t valid = 0;
  for (int v = 0; v < f.height(); ++v)
    for (int u = 0; u < f.width(); ++u) valid += f.hasPoint(u, v) ? 1 : 0;
  maxPoints = std::max<std::size_t>(1, maxPoints);
  const int stride = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(valid) / maxPoints))));
  out.minHeight = INFINITY;
  out.maxHeight = -INFINITY;
  for (int v = 0; v < f.height(); v += stride)
    for (int u = 0; u < f.width(); u += stride) {
      if (!f.hasPoint(u, v)) continue;
      const Eigen::Vector3d p = f.pointBase(u, v);
      if (!p.allFinite()) continue;
      out.base.push_back(p.cast<float>());
      const cv::Vec3b c = f.bgr.at<cv::Vec3b>(v, u);
      out.rgb.push_back({c[2], c[1], c[0]});
      out.confidence.push_back(hasConf ? static_cast<float>(conf.at<double>(v, u)) : NAN);
      out.minHeight = std::min(out.minHeight, static_cast<float>(p.z()));
      out.maxHeight = std::max(out.maxHeight, static_cast<float>(p.z()));
    }
  if (out.base.empty()) out.minHeight = out.maxHeight = 0;
  return out;
}

std::array<std::uint8_t, 3> pointColour(const CloudPoints& cloud, std::size_t i, CloudColoring coloring) {
  if (coloring == CloudColoring::Rgb) return cloud.rgb[i];
  double t = 0;
  if (coloring == CloudColoring::Confidence) {
    t = cloud.confidence[i];
    if (!std::isfinite(t)) return {110, 110, 110};
  } else {
    const float span = cloud.maxHeight - cloud.minHeight;
    t = span > 0 ? (cloud.base[i].z() - cloud.minHeight) / span : 0;
  }
  unsigned char rgb[3];
  scaleRgb(t, rgb);
  return {rgb[0], rgb[1], rgb[2]};
}

std::vector<Waypoint> planPath(const PlanDraft& draft) {
  std::vector<Waypoint> path;
  const auto& reports = draft.verification().steps;
  bool closed = false;
  for (std::size_t i = 0; i < draft.size(); ++i) {
    const DraftStep& s = draft.step(i);
    if (!s.parse.ok()) continue;
    const plan::Action& a = *s.parse.action;
    if (a.kind == plan::ActionKind::Grasp) closed = true;
    if (a.kind == plan::ActionKind::Release) closed = false;
    if (a.kind != plan::ActionKind::MoveTo) continue;
    std::optional<Eigen::Vector3d> at = a.position;
    if (i < reports.size() && reports[i].effector) at = reports[i].effector;
    if (!at || !at->allFinite()) continue;
    Waypoint w;
    w.position = *at;
    w.row = i;
    w.gripperClosed = closed;
    for (const auto& f : draft.findingsFor(i))
      if (f.kind == "obstacle_clearance" || f.kind == "path_collision") {
        w.flagged = true;
        w.finding = f.message;
      }
    path.push_back(std::move(w));
  }
  return path;
}

SceneGeometry sceneGeometry(const SceneState* scene, const PlanDraft* draft, std::size_t maxPoints) {
  SceneGeometry g;
  if (scene) {
    g.cloud = cloudPoints(*scene, maxPoints);
    const auto& markers = scene->markers();
    for (std::size_t i = 0; i < markers.size(); ++i) {
      if (!markers[i].hasMarker()) continue;
      g.markers.push_back({markers[i].marker().base, markerLabel(markers[i]), markers[i].operatorCorrected,
                           static_cast<int>(i)});
    }
  }
  if (draft) g.path = planPath(*draft);
  return g;
}

}  // namespace gw::ui
