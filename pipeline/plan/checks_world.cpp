// Checks that need the simulated world: what the gripper holds, where it is, what it grasps.
#include "plan/checks.h"

#include "plan/format.h"
#include "plan/gripper.h"
#include "plan/physical.h"

#include <cmath>
#include <limits>

namespace gw::plan {

namespace {

constexpr double kMarkerRadius = 0.03;  // an object without an extent, seen as a small ball

double distanceToObject(const ObjectState& o, const Eigen::Vector3d& p) {
  if (o.extent) return o.extent->distanceTo(p);
  return std::max(0.0, (o.position - p).norm() - kMarkerRadius);
}

int nearestObject(const WorldState& world, const Eigen::Vector3d& p, double* distance) {
  int best = -1;
  double bestD = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < world.objects.size(); ++i) {
    const double d = distanceToObject(world.objects[i], p);
    if (d < bestD) bestD = d, best = static_cast<int>(i);
  }
  *distance = bestD;
  return best;
}

// Which object this grasp closes on, reporting why none when it cannot; -1 then.
// The grasp as a physical condition: the named (or any) object's points between the pads.
int physicalGraspTarget(StepContext& ctx, const Action& a, const Scene& scene,
                        const WorldState& world, int named, double* opening) {
  const Eigen::Isometry3d tool = gripper::toolPose(*world.effector, world.toolRotation);
  const GraspContact g = graspContact(scene, world, *ctx.collision, tool, named);
  if (named >= 0 && g.namedPoints > 0) {
    *opening = g.opening;
    return named;
  }
  if (named < 0 && g.object >= 0) {
    *opening = g.opening;
    return g.object;
  }
  const int shown = named >= 0 ? named : -1;
  const std::string what =
      shown >= 0 ? "no point of " + scene.objects[static_cast<std::size_t>(shown)].name +
                       " lies between the fingers (its nearest point is " +
                       formatNumber(g.namedDistance) + " m from the fingers' centre)"
                 : "no object lies between the fingers";
  const std::string where = shown >= 0 ? " at " + scene.objects[static_cast<std::size_t>(shown)].name + "'s marker" : "";
  Finding& f = ctx.report(
      FindingType::Logic, "grasp_far_from_object", 3,
      (a.object.empty() ? std::string("grasp") : "grasp('" + a.object + "')") + " with the gripper at " +
          formatPoint(*world.effector) + ": " + what + " (they open " +
          formatNumber(gripper::kMaxOpening) + " m, pads " + formatNumber(gripper::kPadWidth) + " m wide)",
      shown >= 0 ? "move_to " + formatPoint(world.objects[static_cast<std::size_t>(shown)].position) +
                       " (" + scene.objects[static_cast<std::size_t>(shown)].name + "'s marker)" +
                       " before the grasp, so the object is between the fingers"
                 : "move_to an object's marker before the grasp" + where,
      true);
  f.correction["dimension"] = "order";
  if (shown >= 0) {
    const Eigen::Vector3d& p = world.objects[static_cast<std::size_t>(shown)].position;
    f.correction.update({{"insert_before", "move_to"}, {"value", {p.x(), p.y(), p.z()}}});
  }
  return -1;
}

int graspTarget(StepContext& ctx, const Action& a, const Scene& scene, const WorldState& world,
                const VerifierSettings& s, int* named, double* opening) {
  const Eigen::Vector3d& ee = *world.effector;
  *named = -1;
  if (!a.object.empty()) {
    const int i = scene.find(a.object);
    if (i < 0) {
      Finding& f = ctx.report(FindingType::Logic, "grasp_unknown_object", 3,
                              "grasp names '" + a.object + "', which is not in the scene",
                              "grasp one of the objects marked in the image", true);
      f.correction["dimension"] = "object";
      return -1;
    }
    *named = i;
    if (ctx.collision && ctx.collision->hasObject(i) && !world.gripperClosed)
      return physicalGraspTarget(ctx, a, scene, world, i, opening);
    const double d = distanceToObject(world.objects[static_cast<std::size_t>(i)], ee);
    if (d <= s.graspReach) return i;
    const ObjectState& o = world.objects[static_cast<std::size_t>(i)];
    Finding& f = ctx.report(
        FindingType::Logic, "grasp_far_from_object", 3,
        "grasp('" + a.object + "') with the gripper at " + formatPoint(ee) + ", " +
            formatNumber(d) + " m from " + scene.objects[static_cast<std::size_t>(i)].name +
            " (reach " + formatNumber(s.graspReach) + " m)",
        "move_to " + formatPoint(o.position) + " before the grasp", true);
    f.correction.update({{"dimension", "order"}, {"insert_before", "move_to"},
                         {"value", {o.position.x(), o.position.y(), o.position.z()}}});
    return -1;
  }
  if (ctx.collision && !world.gripperClosed) {
    bool anyPoints = false;
    for (std::size_t k = 0; k < scene.objects.size(); ++k) anyPoints |= ctx.collision->hasObject(static_cast<int>(k));
    if (anyPoints) return physicalGraspTarget(ctx, a, scene, world, -1, opening);
  }
  double d = 0;
  const int i = nearestObject(world, ee, &d);
  if (i >= 0 && d <= s.graspReach) return i;
  std::string nearest = i >= 0 ? ", " + formatNumber(d) + " m from the nearest object, " +
                                     scene.objects[static_cast<std::size_t>(i)].name
                               : " and the scene has no objects";
  Finding& f = ctx.report(FindingType::Logic, "grasp_far_from_object", 3,
                          "grasp with the gripper at " + formatPoint(ee) + nearest + " (reach " +
                              formatNumber(s.graspReach) + " m)",
                          i >= 0 ? "move_to " +
                                       formatPoint(world.objects[static_cast<std::size_t>(i)].position) +
                                       " before the grasp"
                                 : "grasp only where an object is",
                          true);
  f.correction["dimension"] = "order";
  return -1;
}

}  // namespace

void checkForce(StepContext& ctx, const Action& a, const Scene& scene, int object,
                const VerifierSettings& s) {
  const bool fragile = object >= 0 && scene.objects[static_cast<std::size_t>(object)].fragile;
  const std::string name = object >= 0 ? scene.objects[static_cast<std::size_t>(object)].name : "";
  if (!a.forceN) {
    if (!fragile) return;
    Finding& f = ctx.report(FindingType::Parameter, "force_unspecified_fragile", 2,
                            "grasp of the fragile " + name + " gives no force; the gripper's "
                            "default may exceed " + formatNumber(s.fragileForceN, 0) + " N",
                            "give force=" + formatNumber(s.fragileForceN * 0.8, 0) + " (at most " +
                                formatNumber(s.fragileForceN, 0) + " N)",
                            false);
    f.confidence = 0.7;
    f.correction.update({{"dimension", "force"}, {"op", "<="}, {"value", s.fragileForceN}});
    return;
  }
  const double force = *a.forceN;
  if (!(force > 0)) {
    Finding& f = ctx.report(FindingType::Parameter, "force_not_positive", 3,
                            "grip force " + formatNumber(force, 1) + " N is not positive",
                            "give a force between 1 and " + formatNumber(s.maxForceN, 0) + " N", true);
    f.correction.update({{"dimension", "force"}, {"op", ">"}, {"value", 0}});
    return;
  }
  const bool overMax = force > s.maxForceN;
  if (fragile && force > s.fragileForceN) {
    Finding& f = ctx.report(FindingType::Parameter, "force_above_fragile_limit", 5,
                            "grip force " + formatNumber(force, 1) + " N on the fragile " + name +
                                " exceeds the fragile-object limit of " +
                                formatNumber(s.fragileForceN, 0) + " N",
                            "use at most " + formatNumber(s.fragileForceN, 0) + " N, e.g. grasp('" +
                                name + "', force=" + formatNumber(s.fragileForceN * 0.8, 0) + ")",
                            overMax);
    f.correction.update({{"dimension", "force"}, {"op", "<="}, {"value", s.fragileForceN}});
  } else if (overMax) {
    Finding& f = ctx.report(FindingType::Parameter, "force_above_max", 4,
                            "grip force " + formatNumber(force, 1) + " N exceeds the gripper maximum of " +
                                formatNumber(s.maxForceN, 0) + " N",
                            "use at most " + formatNumber(s.maxForceN, 0) + " N", true);
    f.correction.update({{"dimension", "force"}, {"op", "<="}, {"value", s.maxForceN}});
  }
}

void simulateGrasp(StepContext& ctx, const Action& a, const Scene& scene, WorldState& world,
                   const VerifierSettings& s) {
  if (!world.effector) {
    Finding& f = ctx.report(FindingType::Logic, "grasp_position_unknown", 3,
                            "grasp before any move_to: where the gripper is is unknown",
                            "move_to the object's marker before grasping it", true);
    f.correction["dimension"] = "order";
    checkForce(ctx, a, scene, a.object.empty() ? -1 : scene.find(a.object), s);
    return;
  }
  if (world.gripperClosed) {
    const std::string what =
        world.held >= 0 ? "already holding " + scene.objects[static_cast<std::size_t>(world.held)].name
                        : "the gripper is already closed";
    Finding& f = ctx.report(FindingType::Logic, "grasp_while_holding", 3,
                            "grasp while " + what,
                            "release() first, or remove this grasp", true);
    f.correction["dimension"] = "order";
  }
  int named = -1;
  double opening = 0;
  const int target = graspTarget(ctx, a, scene, world, s, &named, &opening);
  checkForce(ctx, a, scene, target >= 0 ? target : named, s);
  if (!ctx.applies) return;
  // What it rested on before it was lifted: the held object may touch it on the way up.
  int support = kBodyNone;
  if (target >= 0 && ctx.collision) {
    const ObjectState& o = world.objects[static_cast<std::size_t>(target)];
    support = o.rest ? o.rest->body : restOf(target, scene, world, *ctx.collision).body;
  }
  world.grasp(target);
  world.opening = target >= 0 ? opening : 0.0;
  world.heldSupport = support;
}

void simulateRelease(StepContext& ctx, const Action& a, const Scene& scene, WorldState& world) {
  if (!world.gripperClosed) {
    Finding& f = ctx.report(FindingType::Logic, "release_without_grasp", 3,
                            "release() while nothing is held",
                            "remove this release, or grasp an object before it", true);
    f.correction.update({{"dimension", "order"}, {"remove_step", ctx.step.id}});
    return;
  }
  if (!a.object.empty() && world.held >= 0 && scene.find(a.object) != world.held) {
    Finding& f = ctx.report(FindingType::Logic, "release_other_object", 2,
                            "release('" + a.object + "') but the gripper holds " +
                                scene.objects[static_cast<std::size_t>(world.held)].name,
                            "write release() or name the held object", false);
    f.correction["dimension"] = "object";
  }
  if (!ctx.applies) return;
  const int object = world.held;
  if (object >= 0 && ctx.collision && ctx.collision->hasObject(object)) {
    const Rest rest = restOf(object, scene, world, *ctx.collision);
    const std::string& name = scene.objects[static_cast<std::size_t>(object)].name;
    if (rest.known && !rest.supported) {
      const std::string why =
          rest.body == kBodyNone
              ? "nothing lies under it"
          : rest.drop > kRestReach
              ? "its lowest point is " + formatNumber(rest.drop) + " m above " + bodyName(scene, rest.body) +
                    " (it rests only within " + formatNumber(kRestReach) + " m)"
          : rest.hung && !rest.throughHook
              ? "it lies along the hook of " + bodyName(scene, rest.body) +
                    " instead of across it (nothing of it comes down beside the hook: it would roll off)"
              : std::string("its centre is not over what it touches on ") + bodyName(scene, rest.body) +
                    (rest.hung ? " (it hangs past the end of the hook)" : "");
      Finding& f = ctx.report(FindingType::Constraint, "release_unsupported", 4,
                              "release() lets go of " + name + " where it would not stay: " + why +
                                  "; it would fall",
                              rest.hung && !rest.throughHook
                                  ? "rotate what it holds so that it crosses the hook, then release"
                                  : "lower it until it rests on a surface, its centre over the support, "
                                    "then release",
                              false);
      f.correction.update({{"dimension", "position.z"}, {"op", "support"}, {"object", name}});
    }
    world.objects[static_cast<std::size_t>(object)].rest = rest;
  }
  world.release();
}

}  // namespace gw::plan
