// What a newer view of the cell changes for the rest of a plan (see the header).
#include "plan/scene_change.h"

#include "plan/obstacles.h"
#include "plan/format.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <set>

namespace gw::plan {
namespace {

// A move_to that ends this close beside an object (or above it, up to a pre-grasp height) is
// about that object: it reaches for it, or places on it.
constexpr double kBesideM = 0.03;
constexpr double kAboveM = 0.25;
// A grasp without a name closes on the object within this of the effector.
constexpr double kGraspReachM = 0.05;
// New cloud points this close to the effector where the rest begins are the arm and what it holds.
constexpr double kArmM = 0.15;

Eigen::Vector3d centreOf(const SceneObject& o) { return o.extent ? Eigen::Vector3d(0.5 * (o.extent->min + o.extent->max)) : o.marker; }

// Distance from p to the object: to its extent when it has one, else to its marker.
double distanceTo(const SceneObject& o, const Eigen::Vector3d& p) { return o.extent ? o.extent->distanceTo(p) : (o.marker - p).norm(); }

bool about(const SceneObject& o, const Eigen::Vector3d& target) {
  if (!o.extent) return (o.marker - target).norm() <= kBesideM + 0.02;
  const Box& b = *o.extent;
  const double dx = std::max({b.min.x() - target.x(), 0.0, target.x() - b.max.x()});
  const double dy = std::max({b.min.y() - target.y(), 0.0, target.y() - b.max.y()});
  return std::hypot(dx, dy) <= kBesideM && target.z() >= b.min.z() - kBesideM && target.z() <= b.max.z() + kAboveM;
}

// The object a name means: the same name, else the same normalized name when only one has it.
int byName(const Scene& scene, const std::string& name) {
  for (size_t k = 0; k < scene.objects.size(); ++k)
    if (scene.objects[k].name == name) return static_cast<int>(k);
  const std::string wanted = normalizedObjectName(name);
  int found = -1;
  for (size_t k = 0; k < scene.objects.size(); ++k)
    if (normalizedObjectName(scene.objects[k].name) == wanted) {
      if (found >= 0) return -1;  // ambiguous
      found = static_cast<int>(k);
    }
  return found;
}

// now's object for each approved one (-1: gone): the same name first, then the nearest centres
// (the approved centres moved as the steps done carried them).
std::vector<int> matchObjects(const Scene& approved, const std::vector<Eigen::Vector3d>& shift, const Scene& now,
                              double radius) {
  std::vector<int> match(approved.objects.size(), -1);
  std::vector<bool> taken(now.objects.size(), false);
  for (size_t i = 0; i < approved.objects.size(); ++i)
    for (size_t j = 0; j < now.objects.size(); ++j)
      if (!taken[j] && now.objects[j].name == approved.objects[i].name) {
        match[i] = static_cast<int>(j);
        taken[j] = true;
        break;
      }
  struct Pair {
    double d;
    size_t i, j;
  };
  std::vector<Pair> pairs;
  for (size_t i = 0; i < approved.objects.size(); ++i)
    for (size_t j = 0; j < now.objects.size(); ++j)
      if (match[i] < 0 && !taken[j]) {
        const double d = (centreOf(approved.objects[i]) + shift[i] - centreOf(now.objects[j])).norm();
        if (d <= radius) pairs.push_back({d, i, j});
      }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
  for (const Pair& p : pairs)
    if (match[p.i] < 0 && !taken[p.j]) match[p.i] = static_cast<int>(p.j), taken[p.j] = true;
  return match;
}

// One step as the approved scene places it: the objects it is about and the motion it makes.
struct StepUse {
  std::set<int> objects;  // approved indices
  std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> segment;
  int held = -1;  // what it carries
};

// The plan walked on the approved scene: what each step is about and where it moves, with the
// objects carried along (a held object moves with the effector and stays where it is released).
// At `firstRemaining`: where the effector is and how far each object has been carried.
struct Walk {
  std::vector<StepUse> uses;
  std::optional<Eigen::Vector3d> effector;
  std::vector<Eigen::Vector3d> shift;
};

Walk walk(const Scene& scene, const Plan& plan, std::size_t firstRemaining) {
  Walk w;
  w.uses.resize(plan.steps.size());
  std::vector<Eigen::Vector3d> shift(scene.objects.size(), Eigen::Vector3d::Zero());
  // An object where the steps so far put it: its marker and extent only (no copy of its points).
  const auto shifted = [&](size_t k) {
    SceneObject o;
    o.marker = scene.objects[k].marker + shift[k];
    if (scene.objects[k].extent) o.extent = scene.objects[k].extent->shifted(shift[k]);
    return o;
  };
  std::optional<Eigen::Vector3d> effector;
  int held = -1;
  for (size_t i = 0; i < plan.steps.size(); ++i) {
    if (i == firstRemaining) w.effector = effector, w.shift = shift;
    StepUse& u = w.uses[i];
    u.held = held;
    if (held >= 0) u.objects.insert(held);
    if (!plan.steps[i].parse.ok()) continue;
    const Action& a = *plan.steps[i].parse.action;
    const int named = a.object.empty() ? -1 : byName(scene, a.object);
    if (named >= 0) u.objects.insert(named);
    switch (a.kind) {
      case ActionKind::MoveTo: {
        std::optional<Eigen::Vector3d> target = a.position;
        if (!target && named >= 0) target = shifted(static_cast<size_t>(named)).marker;
        if (!target) break;
        for (size_t k = 0; k < scene.objects.size(); ++k)
          if (static_cast<int>(k) != held && about(shifted(k), *target)) u.objects.insert(static_cast<int>(k));
        if (effector) {
          u.segment = std::make_pair(*effector, *target);
          if (held >= 0) shift[static_cast<size_t>(held)] += *target - *effector;
        }
        effector = target;
        break;
      }
      case ActionKind::Grasp: {
        int object = named;
        if (object < 0 && effector) {
          double best = kGraspReachM;
          for (size_t k = 0; k < scene.objects.size(); ++k)
            if (const double d = distanceTo(shifted(k), *effector); d <= best) best = d, object = static_cast<int>(k);
        }
        if (object >= 0) u.objects.insert(object);
        held = object;
        break;
      }
      case ActionKind::Release:
        if (effector)
          for (size_t k = 0; k < scene.objects.size(); ++k)
            if (static_cast<int>(k) != held && about(shifted(k), *effector)) u.objects.insert(static_cast<int>(k));
        held = -1;
        break;
      case ActionKind::Rotate:
        break;
    }
  }
  if (firstRemaining >= plan.steps.size()) w.effector = effector, w.shift = shift;
  return w;
}

// Whether the segment a-b passes within `clearance` of the box.
bool segmentNearBox(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Box& box, double clearance) {
  const int samples = std::max(2, static_cast<int>(std::ceil((b - a).norm() / 0.005)) + 1);
  for (int s = 0; s < samples; ++s) {
    const double t = static_cast<double>(s) / (samples - 1);
    if (box.distanceTo(a + t * (b - a)) <= clearance) return true;
  }
  return false;
}

Box boxOf(const SceneObject& o) { return o.extent ? *o.extent : Box{o.marker, o.marker}; }

}  // namespace

SceneChange compareScenes(const Scene& approved, const Scene& now, const Plan& plan, std::size_t firstRemaining,
                          const SceneChangeParams& params) {
  SceneChange out;
  const Walk walked = walk(approved, plan, firstRemaining);
  const std::vector<int> match = matchObjects(approved, walked.shift, now, params.matchRadiusM);
  const std::vector<StepUse>& uses = walked.uses;
  const std::optional<Eigen::Vector3d>& effector = walked.effector;
  std::set<int> usedLater;  // approved objects a remaining step is about
  for (size_t i = firstRemaining; i < uses.size(); ++i) usedLater.insert(uses[i].objects.begin(), uses[i].objects.end());

  std::set<int> changed;  // approved objects moved or gone
  for (size_t i = 0; i < approved.objects.size(); ++i) {
    const SceneObject& was = approved.objects[i];
    const bool later = usedLater.count(static_cast<int>(i)) > 0;
    if (match[i] < 0) {
      out.gone.push_back(was.name);
      changed.insert(static_cast<int>(i));
      out.notes.push_back(was.name + " is not in the new view" + (later ? " (a remaining step is about it)" : ""));
      continue;
    }
    // Where the steps done have put it: carried objects are expected where they were taken.
    const Eigen::Vector3d expected = centreOf(was) + walked.shift[i];
    const double by = (centreOf(now.objects[static_cast<size_t>(match[i])]) - expected).norm();
    if (!(by > params.moveToleranceM)) continue;
    out.moved.push_back({was.name, by, later});
    changed.insert(static_cast<int>(i));
    out.notes.push_back(was.name + " moved " + formatNumber(by * 100, 1) + " cm" +
                        (later ? " (a remaining step is about it)" : " (no remaining step is about it)"));
  }

  std::set<size_t> affected;
  for (size_t i = firstRemaining; i < uses.size(); ++i)
    for (int k : uses[i].objects)
      if (changed.count(k)) affected.insert(i);

  // In the way of a remaining motion: what the new view has that the approved one did not (its
  // objects not matched), and bystanders that moved into the path.
  std::vector<bool> matched(now.objects.size(), false);
  for (int j : match)
    if (j >= 0) matched[static_cast<size_t>(j)] = true;
  std::vector<std::pair<size_t, Box>> newThings;  // (now's index, box)
  for (size_t j = 0; j < now.objects.size(); ++j)
    if (!matched[j]) newThings.emplace_back(j, boxOf(now.objects[j]));
  for (size_t i = 0; i < approved.objects.size(); ++i)
    if (match[i] >= 0 && changed.count(static_cast<int>(i)) && !usedLater.count(static_cast<int>(i)))
      newThings.emplace_back(static_cast<size_t>(match[i]), boxOf(now.objects[static_cast<size_t>(match[i])]));
  for (const auto& [j, box] : newThings) {
    bool inTheWay = false;
    for (size_t i = firstRemaining; i < uses.size(); ++i) {
      if (!uses[i].segment) continue;
      if (segmentNearBox(uses[i].segment->first, uses[i].segment->second, box, params.clearanceM)) {
        inTheWay = true;
        affected.insert(i);
      }
    }
    if (inTheWay) {
      ++out.newObstacles;
      out.notes.push_back(now.objects[j].name + " lies within " + formatNumber(params.clearanceM * 100, 0) +
                          " cm of a remaining motion");
    }
  }

  // Cloud points near a remaining motion that the approved cloud had nowhere near (a hand, a
  // box put down), less those of the new view's objects (judged above) and of the arm itself.
  if (now.cloud && approved.cloud) {
    const auto isOld = [&](const Eigen::Vector3d& p) {
      if (effector && (p - *effector).norm() <= kArmM) return true;
      for (const auto& o : now.objects)
        if (o.extent && o.extent->contains(p, 0.02)) return true;
      return approved.cloud->clearance(p, p, params.newPointGapM, 0, {}).pointsWithin > 0;
    };
    bool cloudObstacle = false;
    for (size_t i = firstRemaining; i < uses.size(); ++i) {
      if (!uses[i].segment) continue;
      const SegmentClearance c = now.cloud->clearance(uses[i].segment->first, uses[i].segment->second, params.clearanceM, 0, isOld);
      if (c.pointsWithin >= params.newPointsForObstacle) {
        cloudObstacle = true;
        affected.insert(i);
        out.notes.push_back(std::to_string(c.pointsWithin) + " new cloud points within " +
                            formatNumber(params.clearanceM * 100, 0) + " cm of step " + plan.steps[i].id + "'s motion");
      }
    }
    if (cloudObstacle) ++out.newObstacles;
  }
  for (size_t i : affected) out.affectedSteps.push_back(plan.steps[i].id);
  return out;
}

}  // namespace gw::plan
