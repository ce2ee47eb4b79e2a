#include "plan/simulation.h"

#include "plan/format.h"
#include "plan/gripper.h"

#include <algorithm>
#include <cmath>

namespace gw::plan {

WorldState WorldState::initial(const Scene& scene, const std::optional<Eigen::Vector3d>& home) {
  WorldState w;
  w.effector = home;
  for (const auto& o : scene.objects) {
    ObjectState s;
    s.position = o.marker;
    s.extent = o.extent;
    w.objects.push_back(s);
  }
  return w;
}

void WorldState::moveEffector(const Eigen::Vector3d& p) {
  if (held >= 0) {
    ObjectState& o = objects[static_cast<std::size_t>(held)];
    const Eigen::Vector3d next = p + heldOffset;
    if (o.extent) o.extent = o.extent->shifted(next - o.position);
    if (effector) o.motion.pretranslate(p - *effector);
    o.position = next;
    o.moved = true;
  }
  effector = p;
}

void WorldState::rotateTool(const Eigen::Matrix3d& next) {
  if (held >= 0 && effector) {
    // The held object turns with the tool about the TCP: base-frame rotation R1 R0^-1 of the
    // tool pose (plan/gripper.h's toolPose, whose fixed part cancels out).
    ObjectState& o = objects[static_cast<std::size_t>(held)];
    const Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, -1).asDiagonal();
    const Eigen::Matrix3d turn = flip * next * toolRotation.transpose() * flip.transpose();
    Eigen::Isometry3d about = Eigen::Isometry3d::Identity();
    about.translate(*effector);
    about.rotate(turn);
    about.translate(-*effector);
    o.motion = about * o.motion;
    o.position = about * o.position;
    heldOffset = o.position - *effector;
    if (o.extent) {
      // The extent stays axis-aligned: the box around its turned corners.
      Box b{Eigen::Vector3d::Constant(1e9), Eigen::Vector3d::Constant(-1e9)};
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d corner((c & 1) ? o.extent->max.x() : o.extent->min.x(),
                                     (c & 2) ? o.extent->max.y() : o.extent->min.y(),
                                     (c & 4) ? o.extent->max.z() : o.extent->min.z());
        const Eigen::Vector3d q = about * corner;
        b.min = b.min.cwiseMin(q);
        b.max = b.max.cwiseMax(q);
      }
      o.extent = b;
    }
    o.moved = true;
  }
  toolRotation = next;
}

std::vector<Eigen::Isometry3d> WorldState::motions() const {
  std::vector<Eigen::Isometry3d> out;
  out.reserve(objects.size());
  for (const auto& o : objects) out.push_back(o.motion);
  return out;
}

void WorldState::grasp(int object) {
  gripperClosed = true;
  held = object;
  if (object >= 0) objects[static_cast<std::size_t>(object)].rest.reset();
  if (object >= 0 && effector)
    heldOffset = objects[static_cast<std::size_t>(object)].position - *effector;
}

Eigen::Matrix3d rotationMatrix(const Rotation& r) {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  if (r.axisAngle) {
    const Eigen::Vector3d axis = r.axis.norm() > 0 ? r.axis.normalized() : Eigen::Vector3d::UnitZ();
    return Eigen::AngleAxisd(r.angleDeg * kDeg, axis).toRotationMatrix();
  }
  return (Eigen::AngleAxisd(r.yawDeg * kDeg, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(r.pitchDeg * kDeg, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r.rollDeg * kDeg, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

void WorldState::release() {
  if (held >= 0 && effector) objects[static_cast<std::size_t>(held)].graspPoint = *effector;
  gripperClosed = false;
  held = -1;
  opening = gripper::kMaxOpening;
  heldSupport = -3;
  heldOffset.setZero();
}

namespace {

struct Support {
  double top = 0;
  Eigen::Vector2d lo, hi, centre;
};

Support supportOf(const ObjectState& y, double margin) {
  Support s;
  if (y.extent) {
    s.top = y.extent->max.z();
    s.lo = y.extent->min.head<2>().array() - margin;
    s.hi = y.extent->max.head<2>().array() + margin;
    s.centre = (y.extent->min.head<2>() + y.extent->max.head<2>()) / 2;
  } else {
    const double r = std::max(margin, 0.03);
    s.top = y.position.z();
    s.lo = y.position.head<2>().array() - r;
    s.hi = y.position.head<2>().array() + r;
    s.centre = y.position.head<2>();
  }
  return s;
}

bool over(const Support& s, const Eigen::Vector3d& p) {
  return (p.head<2>().array() >= s.lo.array()).all() && (p.head<2>().array() <= s.hi.array()).all();
}

double bottomOf(const ObjectState& x) { return x.extent ? x.extent->min.z() : x.position.z(); }

// The effector position that brings object x's reference point to `wanted` given how it is held.
Eigen::Vector3d effectorFor(const ObjectState& x, const Eigen::Vector3d& wanted) {
  const Eigen::Vector3d offset = x.graspPoint ? Eigen::Vector3d(x.position - *x.graspPoint)
                                              : Eigen::Vector3d::Zero();
  return wanted - offset;
}

struct ClauseCheck {
  bool ok = false;
  std::string why, hint;
};

ClauseCheck checkPlacement(const GoalClause& c, const Scene& scene, const WorldState& w,
                           double tol);

ClauseCheck checkClause(const GoalClause& c, const Scene& scene, const WorldState& w, double tol) {
  const ObjectState& x = w.objects[static_cast<std::size_t>(c.object)];
  const std::string& xName = scene.objects[static_cast<std::size_t>(c.object)].name;
  if (c.kind == GoalKind::Held) {
    ClauseCheck r;
    r.ok = w.held == c.object;
    if (!r.ok) r.why = xName + " is not held at the end", r.hint = "grasp " + xName + " and keep it";
    return r;
  }
  ClauseCheck r;
  if (w.held == c.object) {
    r.why = xName + " is still held at the end";
    r.hint = "add release() after the last move";
    return r;
  }
  r = checkPlacement(c, scene, w, tol);
  if (!r.ok && !x.moved) {
    r.why = xName + " is never moved (" + r.why + ")";
    r.hint = "move_to " + xName + "'s marker " +
             formatPoint(scene.objects[static_cast<std::size_t>(c.object)].marker) +
             ", grasp it, carry it to the goal and " + r.hint;
  }
  return r;
}

// The placement judged on the points (plan/physical.h): where the object came to rest at its
// last release. Empty when it was never released or has no points, so that the clause is judged
// on markers and extents as before.
std::optional<ClauseCheck> checkRest(const GoalClause& c, const Scene& scene, const WorldState& w) {
  const ObjectState& x = w.objects[static_cast<std::size_t>(c.object)];
  if (!x.rest || !x.rest->known) return std::nullopt;
  const Rest& rest = *x.rest;
  const std::string& xName = scene.objects[static_cast<std::size_t>(c.object)].name;
  const auto where = [&](int body) {
    return body >= 0 ? scene.objects[static_cast<std::size_t>(body)].name
                     : body == -1 ? std::string("the table") : std::string("scene points");
  };
  ClauseCheck r;
  if (!rest.supported) {
    r.why = xName + " would not stay where it is released (" +
            (rest.body == -3 ? std::string("nothing under it")
             : rest.drop > 0.015 ? formatNumber(rest.drop) + " m above " + where(rest.body)
             : rest.hung && !rest.throughHook ? "it lies along the hook of " + where(rest.body) + ", not across it"
                                 : "its centre is not over " + where(rest.body)) +
            "): it would fall";
    r.hint = "lower " + xName + " until it rests on its support, its centre over it, then release";
    return r;
  }
  if (c.kind == GoalKind::Hang || c.kind == GoalKind::On) {
    const std::string& yName = scene.objects[static_cast<std::size_t>(c.support)].name;
    if (rest.body != c.support) {
      r.why = xName + " rests on " + where(rest.body) + ", not on " + yName;
    } else if (c.kind == GoalKind::Hang && !rest.hung) {
      r.why = xName + " rests on " + yName + " but does not hang from its hook (its top)";
    } else {
      r.ok = true;
      return r;
    }
    const ObjectState& y = w.objects[static_cast<std::size_t>(c.support)];
    r.hint = "release " + xName + " with the gripper where it " +
             (c.kind == GoalKind::Hang ? "hangs from the top of " : "rests on top of ") + yName +
             " (its marker " + formatPoint(y.position) + ")";
    return r;
  }
  return std::nullopt;  // At, Near, In: judged on where it is, below; it rests, as required
}

ClauseCheck checkPlacement(const GoalClause& c, const Scene& scene, const WorldState& w,
                           double tol) {
  const ObjectState& x = w.objects[static_cast<std::size_t>(c.object)];
  const std::string& xName = scene.objects[static_cast<std::size_t>(c.object)].name;
  if (auto physical = checkRest(c, scene, w)) return *physical;
  ClauseCheck r;
  if (c.kind == GoalKind::At) {
    // The marker, the grasp point or, for a spot on the table, the bottom centre of the extent.
    double d = (x.position - c.point).norm();
    if (x.graspPoint) d = std::min(d, (*x.graspPoint - c.point).norm());
    if (x.extent) {
      const Eigen::Vector3d bottom((x.extent->min.x() + x.extent->max.x()) / 2,
                                   (x.extent->min.y() + x.extent->max.y()) / 2, x.extent->min.z());
      d = std::min(d, (bottom - c.point).norm());
    }
    r.ok = d <= tol;
    if (!r.ok)
      r.why = xName + " ends " + formatNumber(d) + " m from " + formatPoint(c.point),
      r.hint = "release it at " + formatPoint(effectorFor(x, c.point));
    return r;
  }
  const ObjectState& y = w.objects[static_cast<std::size_t>(c.support)];
  const std::string& yName = scene.objects[static_cast<std::size_t>(c.support)].name;
  const Support s = supportOf(y, c.kind == GoalKind::In ? 0.01 : tol);
  const Eigen::Vector3d ref = c.kind == GoalKind::Hang && x.graspPoint ? *x.graspPoint : x.position;
  const double height = c.kind == GoalKind::Hang ? ref.z() - s.top : bottomOf(x) - s.top;
  // Over the support with its marker, or with the middle of its extent (a marker can sit at an
  // end of a long object), or for hanging with its grasp point.
  const bool centred = x.extent && over(s, (x.extent->min + x.extent->max) / 2);
  const bool horizontal = over(s, x.position) || centred || (c.kind == GoalKind::Hang && over(s, ref));
  if (c.kind == GoalKind::Near) {
    const Eigen::Vector2d p = x.position.head<2>();
    const double d = (p - p.cwiseMax(s.lo).cwiseMin(s.hi)).norm();
    r.ok = d <= 0.15;
    if (!r.ok) r.why = xName + " ends " + formatNumber(d) + " m from " + yName;
  } else if (c.kind == GoalKind::In) {
    const double floor = y.extent ? y.extent->min.z() : s.top - 0.05;
    r.ok = horizontal && bottomOf(x) >= floor - 0.01 && bottomOf(x) <= s.top + tol;
    if (!r.ok) r.why = xName + " does not end inside " + yName;
  } else {
    r.ok = horizontal && height >= -0.01 && height <= tol;
    if (!horizontal)
      r.why = xName + " does not end over " + yName;
    else if (height > tol)
      r.why = xName + " is released " + formatNumber(height) + " m above " + yName +
              "'s top, more than " + formatNumber(tol) + " m";
    else if (!r.ok)
      r.why = xName + " would end " + formatNumber(-height) + " m inside " + yName;
  }
  if (!r.ok) {
    Eigen::Vector3d wanted(s.centre.x(), s.centre.y(), s.top + std::min(0.01, tol / 2));
    if (c.kind == GoalKind::On || c.kind == GoalKind::In)
      wanted.z() = s.top + 0.01 + (x.position.z() - bottomOf(x));
    const Eigen::Vector3d target = c.kind == GoalKind::Hang ? wanted : effectorFor(x, wanted);
    r.hint = "release " + xName + " with the gripper at " + formatPoint(target);
  }
  return r;
}

}  // namespace

GoalReport evaluateGoal(const Goal& goal, const Scene& scene, const WorldState& world,
                        double tolerance) {
  GoalReport report;
  if (!goal.understood) {
    report.description = goal.reason;
    return report;
  }
  report.known = true;
  for (const auto& c : goal.clauses) {
    if (!report.description.empty()) report.description += "; ";
    report.description += describeClause(c, scene, tolerance);
    const ClauseCheck check = checkClause(c, scene, world, tolerance);
    if (!check.ok) {
      report.unmet.push_back(check.why);
      report.hints.push_back(check.hint);
    }
  }
  report.reached = report.unmet.empty() && !world.halted;
  if (world.halted) report.unmet.push_back("the robot stopped at " + world.haltedBy);
  return report;
}

}  // namespace gw::plan
