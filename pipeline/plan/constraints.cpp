// Constraint checks against the scene geometry: the table plane and the obstacle cloud.
#include "plan/checks.h"

#include "plan/format.h"

#include <algorithm>
#include <cmath>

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

void checkPath(StepContext& ctx, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
               const Scene& scene, const WorldState& world, const VerifierSettings& s) {
  // Points that are not obstacles for this segment: the table, the held object and every moved
  // object where the scene saw them, and the objects at the segment's start and end.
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
  const double via =
      std::ceil(std::max({a.z(), b.z(), c.closest.z() + s.obstacleClearance + 0.02}) * 100) / 100;
  const Eigen::Vector3d up(a.x(), a.y(), std::min(via, s.safeZone.max.z()));
  const Eigen::Vector3d over(b.x(), b.y(), up.z());
  const std::string route = "go over it: move_to(" + formatPoint(up) + "), move_to(" +
                            formatPoint(over) + "), then down to " + formatPoint(b);
  if (c.pointsColliding >= minPoints) {
    Finding& f = ctx.report(FindingType::Constraint, "path_collision", 5,
                            "the path " + formatPoint(a) + " -> " + formatPoint(b) +
                                " runs through " + name + " (" +
                                std::to_string(c.pointsColliding) + " points closer than " +
                                formatNumber(s.collisionDistance) + " m)",
                            route, true);
    f.correction.update({{"dimension", "path"}, {"op", "via"}, {"value", {up.x(), up.y(), up.z()}}});
    ctx.halts = true;
    return;
  }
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
  if (scene.cloud && world.effector && !ctx.halts)
    checkPath(ctx, *world.effector, target, scene, world, s);
}

}  // namespace gw::plan
