// Constraint checks against the scene geometry: the table plane and the obstacle cloud.
#include "plan/checks.h"

#include "plan/format.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace gw::plan {

namespace {

constexpr double kTablePenetration = 0.005;  // plane-fit noise below which nothing is reported
constexpr double kMarkerBallRadius = 0.06;   // an object without extent, for point exclusion

// The region of the cloud an object's points occupy (where it was when the scene was taken).
bool inOriginalRegion(const SceneObject& o, const Eigen::Vector3d& p, double margin) {
  if (o.extent) return o.extent->contains(p, margin);
  return (o.marker - p).norm() <= kMarkerBallRadius + margin;
}

std::vector<int> objectsNear(const Scene& scene, const Eigen::Vector3d& p, double margin) {
  std::vector<int> out;
  for (std::size_t i = 0; i < scene.objects.size(); ++i)
    if (inOriginalRegion(scene.objects[i], p, margin)) out.push_back(static_cast<int>(i));
  return out;
}

void checkTable(StepContext& ctx, const Eigen::Vector3d& target, const Scene& scene,
                const WorldState& world) {
  const Eigen::Vector4d& plane = *scene.tablePlane;
  const double h = *scene.heightAboveTable(target);
  if (h < -kTablePenetration) {
    const double nz = plane.z();
    const double z = std::fabs(nz) > 0.1 ? target.z() + (-h + 0.01) / nz : target.z();
    Finding& f = ctx.report(FindingType::Constraint, "target_inside_table", 5,
                            "target " + formatPoint(target) + " is " + formatNumber(-h) +
                                " m inside the table",
                            "raise it to z = " + formatNumber(z) + " or more", true);
    f.correction.update({{"dimension", "position.z"}, {"op", ">="}, {"value", z}});
    ctx.halts = true;
    return;
  }
  if (world.held < 0 || !world.effector) return;
  const ObjectState& held = world.objects[static_cast<std::size_t>(world.held)];
  if (!held.extent) return;
  const Box moved = held.extent->shifted(target - *world.effector);
  double lowest = 1e9;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d c((corner & 1) ? moved.max.x() : moved.min.x(),
                            (corner & 2) ? moved.max.y() : moved.min.y(),
                            (corner & 4) ? moved.max.z() : moved.min.z());
    lowest = std::min(lowest, *scene.heightAboveTable(c));
  }
  if (lowest < -kTablePenetration) {
    const double z = target.z() + (-lowest + 0.01);
    const std::string& name = scene.objects[static_cast<std::size_t>(world.held)].name;
    Finding& f = ctx.report(FindingType::Constraint, "held_object_into_table", 5,
                            "at " + formatPoint(target) + " the held " + name + " would be " +
                                formatNumber(-lowest) + " m inside the table",
                            "raise the target to z = " + formatNumber(z) + " or more", true);
    f.correction.update({{"dimension", "position.z"}, {"op", ">="}, {"value", z}});
    ctx.halts = true;
  }
}

std::string obstacleName(const Scene& scene, const Eigen::Vector3d& p, double margin) {
  const auto near = objectsNear(scene, p, margin);
  return near.empty() ? std::string("scene points")
                      : scene.objects[static_cast<std::size_t>(near.front())].name;
}

// The route over an obstacle at `top` (its highest point near the path) from a to b.
std::pair<Eigen::Vector3d, std::string> routeOver(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                                  double top, const VerifierSettings& s) {
  const double via = std::ceil(std::max({a.z(), b.z(), top + s.obstacleClearance + 0.02}) * 100) / 100;
  const Eigen::Vector3d up(a.x(), a.y(), std::min(via, s.safeZone.max.z()));
  const Eigen::Vector3d over(b.x(), b.y(), up.z());
  return {up, "go over it: move_to(" + formatPoint(up) + "), move_to(" + formatPoint(over) +
                  "), then down to " + formatPoint(b)};
}

void checkPath(StepContext& ctx, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
               const Scene& scene, const WorldState& world, const VerifierSettings& s) {
  // The paper's clearance rule, a warning on the TCP's path (the hand's and the held object's
  // collisions are swept with FCL in sweepMotion). Points that do not count here: the table, the
  // held object and every moved object where the scene saw them, and the objects the segment
  // starts or ends at (a grasp or a placement is meant to come close to them).
  std::vector<int> skip = objectsNear(scene, a, s.obstacleClearance);
  for (int i : objectsNear(scene, b, s.obstacleClearance)) skip.push_back(i);
  for (std::size_t i = 0; i < world.objects.size(); ++i)
    if (world.objects[i].moved || static_cast<int>(i) == world.held)
      skip.push_back(static_cast<int>(i));
  auto excluded = [&](const Eigen::Vector3d& p) {
    if (const auto h = scene.heightAboveTable(p); h && *h < s.tableBand) return true;
    for (int i : skip)
      if (inOriginalRegion(scene.objects[static_cast<std::size_t>(i)], p, s.extentMargin))
        return true;
    return false;
  };
  const SegmentClearance c =
      scene.cloud->clearance(a, b, s.obstacleClearance, s.collisionDistance, excluded);
  const auto minPoints = static_cast<std::size_t>(std::max(1, s.minObstaclePoints));
  if (c.pointsWithin < minPoints) return;
  const std::string name = obstacleName(scene, c.closest, s.extentMargin);
  const auto [up, route] = routeOver(a, b, c.closest.z(), s);
  Finding& f = ctx.report(FindingType::Constraint, "obstacle_clearance", 4,
                          "the path " + formatPoint(a) + " -> " + formatPoint(b) + " passes " +
                              formatNumber(c.minDistance) + " m from " + name + " at " +
                              formatPoint(c.closest) + " (" + std::to_string(c.pointsWithin) +
                              " points closer than " + formatNumber(s.obstacleClearance) + " m)",
                          route, false);
  f.confidence = std::min(1.0, 0.5 + 0.05 * static_cast<double>(c.pointsWithin));
  f.correction.update({{"dimension", "path"}, {"op", "via"}, {"value", {up.x(), up.y(), up.z()}}});
}

}  // namespace

void checkConstraints(StepContext& ctx, const Eigen::Vector3d& target, const Scene& scene,
                      const WorldState& world, const VerifierSettings& s) {
  if (scene.tablePlane) checkTable(ctx, target, scene, world);
  // A step refused already (a parameter out of range) does not move: nothing to sweep.
  if (world.effector && !ctx.halts && ctx.executable)
    sweepMotion(ctx, target, world.toolRotation, scene, world, s);
  if (scene.cloud && world.effector && !ctx.halts)
    checkPath(ctx, *world.effector, target, scene, world, s);
}

void sweepMotion(StepContext& ctx, const Eigen::Vector3d& target, const Eigen::Matrix3d& tool,
                 const Scene& scene, const WorldState& world, const VerifierSettings& s) {
  if (!ctx.collision || !world.effector) return;
  const Eigen::Vector3d a = *world.effector;
  const Eigen::Quaterniond r0(world.toolRotation), r1(tool);
  // Samples no farther apart than sweepStep at any point of the hand or the held object: the
  // TCP's travel, and a turn's travel at the farthest point from the TCP.
  double reach = 0.15;  // the palm's far corners
  const bool holds = world.held >= 0 && ctx.collision->hasObject(world.held);
  const Eigen::Isometry3d start = gripper::toolPose(a, world.toolRotation);
  std::vector<Eigen::Isometry3d> motions = world.motions();
  const Eigen::Isometry3d heldStart = holds ? motions[static_cast<std::size_t>(world.held)]
                                            : Eigen::Isometry3d::Identity();
  if (holds)
    for (const auto& p : scene.objects[static_cast<std::size_t>(world.held)].points)
      reach = std::max(reach, (heldStart * p - a).norm());
  const double travel = std::max((target - a).norm(), r0.angularDistance(r1) * reach);
  const double step = s.sweepStep > 0 ? s.sweepStep : 0.01;
  const int samples = std::max(1, static_cast<int>(std::ceil(travel / step)));
  HandState hand;
  hand.opening = world.opening;
  hand.held = holds ? world.held : -1;
  Proximity nearest;
  Eigen::Vector3d at = a;
  for (int i = 1; i <= samples; ++i) {
    const double t = static_cast<double>(i) / samples;
    const Eigen::Vector3d p = a + t * (target - a);
    hand.tool = gripper::toolPose(p, r0.slerp(t, r1).toRotationMatrix());
    if (holds) motions[static_cast<std::size_t>(world.held)] = hand.tool * start.inverse() * heldStart;
    const Proximity q = ctx.collision->nearest(hand, motions, ctx.allowed, s.obstacleClearance);
    if (q.found() && q.distance < nearest.distance) nearest = q, at = p;
    if (q.contact()) break;
  }
  ctx.clearance = nearest;
  if (!nearest.contact()) return;
  const std::string part = nearest.part == HandPart::Held && world.held >= 0
                               ? "held " + scene.objects[static_cast<std::size_t>(world.held)].name
                               : std::string("gripper's ") + handPartName(nearest.part);
  const std::string body = bodyName(scene, nearest.body);
  const bool turning = (target - a).norm() < 1e-9;
  const std::string motion = turning ? "turning the tool at " + formatPoint(a)
                                     : "on the path " + formatPoint(a) + " -> " + formatPoint(target);
  const auto [up, route] = routeOver(a, target, nearest.point.z(), s);
  Finding& f = ctx.report(FindingType::Constraint, "path_collision", 5,
                          "the " + part + " hits " + body + " at " + formatPoint(nearest.point) + " " +
                              motion + " (the TCP at " + formatPoint(at) + ")",
                          turning ? "turn the tool before going down, or farther from " + body
                                  : route,
                          true);
  f.correction.update({{"dimension", "path"},
                       {"op", "via"},
                       {"value", {up.x(), up.y(), up.z()}},
                       {"bodies", {part, body}},
                       {"clearance", 0.0}});
  ctx.halts = true;
}

}  // namespace gw::plan
