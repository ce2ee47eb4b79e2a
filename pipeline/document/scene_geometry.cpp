#include "document/scene_geometry.h"
#include "projection/fusion.h"

#include "plan/format.h"
#include "plan/gripper.h"

#include "document/colour_scale.h"

#include <algorithm>
#include <cmath>

namespace gw::document {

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
  const std::size_t expected = valid / (std::size_t(stride) * std::size_t(stride)) + std::size_t(f.width());
  out.base.reserve(expected);
  out.rgb.reserve(expected);
  out.sensor.reserve(expected);
  const cv::Mat sensors = projection::sensorMap(f);
  out.confidence.reserve(expected);
  for (int v = 0; v < f.height(); v += stride)
    for (int u = 0; u < f.width(); u += stride) {
      if (!f.hasPoint(u, v)) continue;
      const Eigen::Vector3d p = f.pointBase(u, v);
      if (!p.allFinite()) continue;
      out.base.push_back(p.cast<float>());
      const cv::Vec3b c = f.bgr.at<cv::Vec3b>(v, u);
      out.rgb.push_back({c[2], c[1], c[0]});
      out.confidence.push_back(hasConf ? static_cast<float>(conf.at<double>(v, u)) : NAN);
      out.sensor.push_back(sensors.at<std::uint8_t>(v, u));
      out.minHeight = std::min(out.minHeight, static_cast<float>(p.z()));
      out.maxHeight = std::max(out.maxHeight, static_cast<float>(p.z()));
    }
  if (out.base.empty()) out.minHeight = out.maxHeight = 0;
  return out;
}

std::array<std::uint8_t, 3> sensorColour(std::uint8_t sensor) {
  switch (static_cast<projection::PointSensor>(sensor)) {
    case projection::PointSensor::DepthCamera: return {70, 130, 230};
    case projection::PointSensor::Lidar: return {245, 130, 20};
    case projection::PointSensor::LidarDensified: return {250, 215, 70};
    case projection::PointSensor::None: break;
  }
  return {110, 110, 110};
}

std::array<std::uint8_t, 3> pointColour(const CloudPoints& cloud, std::size_t i, CloudColoring coloring) {
  if (coloring == CloudColoring::Rgb) return cloud.rgb[i];
  if (coloring == CloudColoring::Sensor) return sensorColour(i < cloud.sensor.size() ? cloud.sensor[i] : 0);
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
  bool halted = false;  // an earlier step stops the robot: this one and the rest never run
  for (std::size_t i = 0; i < draft.size(); ++i) {
    const DraftStep& s = draft.step(i);
    for (const auto& f : draft.findingsFor(i)) halted |= f.kind == "after_irrecoverable";
    if (!s.parse.ok()) continue;
    const plan::Action& a = *s.parse.action;
    if (a.kind == plan::ActionKind::Grasp) closed = true;
    if (a.kind == plan::ActionKind::Release) closed = false;
    if (a.kind != plan::ActionKind::MoveTo) continue;
    std::optional<Eigen::Vector3d> at = a.position;
    // Where the simulated arm is after the step, unless it never got there: then the planned
    // target (so that later labels do not all pile up at the last pose reached).
    const std::optional<Eigen::Vector3d> effector = i < reports.size() ? reports[i].effector : std::nullopt;
    const bool refused = i < reports.size() && !reports[i].executable && a.position && effector &&
                         (*effector - *a.position).norm() > 1e-3;
    const bool reached = !halted && !refused;
    if (reached && effector) at = effector;
    if (!at || !at->allFinite()) continue;
    Waypoint w;
    w.position = *at;
    w.reached = reached;
    w.row = i;
    w.gripperClosed = closed;
    bool collision = false;
    for (const auto& f : draft.findingsFor(i))
      if (f.kind == "obstacle_clearance" || f.kind == "path_collision") {
        w.flagged = true;
        w.finding = f.message;
        collision |= f.kind == "path_collision";
      }
    if (i < reports.size() && reports[i].clearance) {
      const auto& c = *reports[i].clearance;
      w.clearanceM = c.distance;
      w.clearance = plan::formatNumber(c.distance) + " m: " + reports[i].clearancePart + " to " +
                    reports[i].clearanceBody;
    }
    // The swept volume of a colliding motion: from where the step before left the effector.
    if (collision && i > 0 && i - 1 < reports.size() && reports[i - 1].effector) {
      const Eigen::Vector3d from = *reports[i - 1].effector;
      const Eigen::Matrix3d tool = reports[i - 1].toolRotation;
      w.opening = reports[i - 1].opening;
      const int samples = std::max(1, static_cast<int>(std::ceil((*at - from).norm() / 0.02)));
      for (int k = 0; k <= samples && k <= 200; ++k)
        w.swept.push_back(plan::gripper::toolPose(from + (*at - from) * (static_cast<double>(k) / samples), tool));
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
      g.markers.push_back({markers[i].marker().base, markers::markerLabel(markers[i]), markers[i].operatorCorrected,
                           static_cast<int>(i)});
    }
  }
  if (draft) g.path = planPath(*draft);
  if (scene) g.workspace = scene->perception().segmentation.workspace;
  return g;
}

namespace {

bool finite(const Eigen::Isometry3d& f) { return f.matrix().allFinite(); }

// Thick at the base, thinner towards the wrist; the segment ending at the tcp runs between the
// fingers, so it stays a thin spindle that does not hide them.
double linkRadius(std::size_t segment, std::size_t segments) {
  if (segment + 1 == segments) return 0.012;
  return std::max(0.03, 0.065 - 0.005 * static_cast<double>(segment));
}

ArmSegment boxSegment(ArmSegment::Part part, const Eigen::Isometry3d& frame, const Eigen::Vector3d& centre,
                      const Eigen::Vector3d& size) {
  ArmSegment s;
  s.part = part;
  s.shape = ArmSegment::Shape::Box;
  s.pose = Eigen::Isometry3d::Identity();
  s.pose.linear() = frame.linear();
  s.pose.translation() = frame * centre;
  s.size = size;
  return s;
}

void addGripper(const Eigen::Isometry3d& tcp, double opening, std::vector<ArmSegment>& out) {
  const double t = kFingerThickness, length = kFingerLength, width = 0.02;
  for (double side : {-1.0, 1.0})
    out.push_back(boxSegment(ArmSegment::Part::Finger, tcp, {0, side * (opening + t) / 2, -length / 2},
                             {width, t, length}));
  out.push_back(boxSegment(ArmSegment::Part::Palm, tcp, {0, 0, -length - 0.01}, {0.05, opening + 2 * t + 0.02, 0.02}));
}

void addHeld(const ArmGlyph& arm, std::vector<ArmSegment>& out) {
  if (!arm.heldPosition || !arm.heldPosition->allFinite()) return;
  const auto& e = arm.heldExtent;
  const bool boxed = e && e->min.allFinite() && e->max.allFinite() && (e->max - e->min).minCoeff() > 0 &&
                     (e->max - e->min).maxCoeff() < 2.0;
  if (!boxed) {
    ArmSegment s;
    s.part = ArmSegment::Part::Held;
    s.shape = ArmSegment::Shape::Sphere;
    s.from = s.to = *arm.heldPosition;
    s.radius = 0.03;
    out.push_back(s);
    return;
  }
  // The extent stays axis-aligned in the base frame: it is the box perception measured, carried.
  out.push_back(boxSegment(ArmSegment::Part::Held, Eigen::Isometry3d::Identity(),
                           *arm.heldPosition + (e->min + e->max) / 2, e->max - e->min));
}

}  // namespace

std::vector<ArmSegment> armSegments(const ArmGlyph& arm) {
  std::vector<ArmSegment> out;
  const auto& frames = arm.linkFrames;
  if (frames.empty() || frames.size() > kMaxArmFrames) return out;
  const std::size_t segments = frames.size() - 1;
  for (std::size_t i = 0; i < segments; ++i) {
    if (!finite(frames[i]) || !finite(frames[i + 1])) continue;
    const Eigen::Vector3d a = frames[i].translation(), b = frames[i + 1].translation();
    if ((b - a).norm() < 1e-6) continue;
    ArmSegment s;
    s.from = a;
    s.to = b;
    s.radius = linkRadius(i, segments);
    out.push_back(s);
  }
  std::optional<Eigen::Vector3d> lastJoint;
  for (std::size_t i = 1; i + 1 < frames.size(); ++i) {
    if (!finite(frames[i])) continue;
    const Eigen::Vector3d at = frames[i].translation();
    if (lastJoint && (at - *lastJoint).norm() < 1e-3) continue;  // joints that share an origin
    ArmSegment s;
    s.part = ArmSegment::Part::Joint;
    s.shape = ArmSegment::Shape::Sphere;
    s.from = s.to = at;
    s.radius = 1.15 * std::max(linkRadius(i - 1, segments), linkRadius(i, segments));
    out.push_back(s);
    lastJoint = at;
  }
  const double opening = std::isfinite(arm.gripperOpening) ? std::clamp(arm.gripperOpening, 0.0, 0.3) : 0.0;
  if (finite(frames.back())) addGripper(frames.back(), opening, out);
  addHeld(arm, out);
  return out;
}

ArmGlyph armGlyph(const robot::ArmState& state, const plan::Scene& scene) {
  ArmGlyph g;
  g.linkFrames = state.linkFrames;
  g.gripperOpening = state.gripperOpening;
  g.heldPosition = state.heldPosition;
  if (!state.heldObject.empty()) {
    const int k = scene.find(state.heldObject);
    if (k >= 0 && scene.objects[static_cast<std::size_t>(k)].extent) {
      const auto& o = scene.objects[static_cast<std::size_t>(k)];
      g.heldExtent = o.extent->shifted(-o.marker);
    }
  }
  return g;
}

}  // namespace gw::document
