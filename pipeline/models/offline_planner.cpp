#include "models/offline_planner.h"
#include "core/numbers.h"

#include "models/answer.h"
#include "task/task_parser.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

using nlohmann::json;

namespace gw::models {

// The task text is read by the task stage (task/task_parser.h).
using task::graspedAtTop;
using task::Intent;
using task::IntentKind;
using task::ParsedTask;
using task::parseTask;
using task::supportedTaskPatterns;

namespace {

constexpr std::size_t kMaxObjects = 512;

struct PlanObject {
  std::string name;
  int label = 0;
  bool fragile = false;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  bool hasExtent = false;
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero();
};

struct Limits {
  double maxForce = 10, fragileForce = 5;
  Eigen::Vector3d safeMin{0, 0, 0}, safeMax{1, 1, 1};
};

bool readVector(const json& j, Eigen::Vector3d& out) {
  if (!j.is_array() || j.size() != 3) return false;
  for (int i = 0; i < 3; ++i) {
    if (!j[i].is_number() || !std::isfinite(j[i].get<double>())) return false;
    out[i] = j[i].get<double>();
  }
  return true;
}

Result<std::vector<PlanObject>> readObjects(const json& context) {
  const auto list = context.find("objects");
  if (list == context.end() || !list->is_array())
    return makeError("the offline planner needs the scene's objects in the request context");
  if (list->size() > kMaxObjects)
    return makeError("the scene has " + std::to_string(list->size()) + " objects, more than the planner's limit of " +
                     std::to_string(kMaxObjects));
  std::vector<PlanObject> objects;
  for (std::size_t i = 0; i < list->size(); ++i) {
    const json& o = (*list)[i];
    PlanObject p;
    if (!o.is_object() || !o.contains("name") || !o["name"].is_string() || !readVector(o.value("position", json()), p.position))
      return makeError("object " + std::to_string(i) + " of the request context has no name or no position [x, y, z]");
    p.name = o["name"].get<std::string>();
    p.label = o.value("label", 0);
    p.fragile = o.value("fragile", false);
    p.hasExtent = readVector(o.value("extent_min", json()), p.min) && readVector(o.value("extent_max", json()), p.max);
    objects.push_back(p);
  }
  return objects;
}

Limits readLimits(const json& context) {
  Limits limits;
  const json c = context.value("constraints", json::object());
  if (!c.is_object()) return limits;
  limits.maxForce = c.value("max_grip_force_n", limits.maxForce);
  limits.fragileForce = c.value("fragile_grip_force_n", limits.fragileForce);
  const json zone = c.value("safe_zone", json::object());
  if (zone.is_object()) {
    readVector(zone.value("min", json()), limits.safeMin);
    readVector(zone.value("max", json()), limits.safeMax);
  }
  return limits;
}

std::string number(double v) {
  if (std::fabs(v) < 0.0005) v = 0;  // never print "-0.000"
  return formatFixed(v, 3);
}

std::string pointText(const Eigen::Vector3d& p) {
  return "[" + number(p.x()) + ", " + number(p.y()) + ", " + number(p.z()) + "]";
}

json pointJson(const Eigen::Vector3d& p) {
  json a = json::array();
  for (int i = 0; i < 3; ++i) a.push_back(std::round(p[i] * 1000.0) / 1000.0);
  return a;
}

class PlanWriter {
 public:
  PlanWriter(std::vector<PlanObject> objects, Limits limits, OfflinePlannerOptions options)
      : objects_(std::move(objects)), limits_(limits), options_(options) {}

  void run(const Intent& intent);
  // A re-plan continues executed steps: the arm starts at `effector`, holding `held` (-1: nothing).
  void startAt(int held, const Eigen::Vector3d& effector) {
    if (held >= 0) held_ = held;
    last_ = effector;
  }
  void issue(std::string text) { issues_.push_back(std::move(text)); }
  json answer(const std::vector<PlanObject>& initial) const;

 private:
  bool inSafeZone(const Eigen::Vector3d& p) const {
    return (p.array() >= limits_.safeMin.array() - 1e-9).all() && (p.array() <= limits_.safeMax.array() + 1e-9).all();
  }
  Eigen::Vector3d above(const Eigen::Vector3d& p) const {
    Eigen::Vector3d a = p;
    a.z() = std::min(p.z() + options_.approachHeightM, limits_.safeMax.z());
    return a;
  }
  void step(const std::string& action) { steps_.push_back({{"step_id", static_cast<int>(steps_.size()) + 1}, {"action", action}}); }
  void moveTo(const Eigen::Vector3d& p) {
    step("move_to(" + pointText(p) + ")");
    last_ = p;
  }
  // Travel to `p` level: rise first where it lies much higher (more than kRiseFirstM), and go
  // over at the current height before descending where it lies much lower, so that no path
  // climbs or dives past what stands under it (a stand's hook next to where the arm is).
  void travelTo(const Eigen::Vector3d& p) {
    if (last_ && p.z() > last_->z() + kRiseFirstM) moveTo({last_->x(), last_->y(), p.z()});
    if (last_ && p.z() < last_->z() - kRiseFirstM) moveTo({p.x(), p.y(), last_->z()});
    moveTo(p);
  }
  static constexpr double kRiseFirstM = 0.05;
  static constexpr double kSamePlaceM = 0.003;
  static constexpr double kCarryClearanceM = 0.03;
  Eigen::Vector3d carryApproach(int object, const Eigen::Vector3d& target) const;
  bool reachable(const Eigen::Vector3d& p, const std::string& what, const Intent& intent);
  Eigen::Vector3d graspPoint(int object) const;
  Eigen::Vector3d effectorForPlace(int object, const Eigen::Vector3d& point) const;
  Eigen::Vector3d besidePoint(int object, int neighbour) const;
  bool pick(int object, const Intent& intent);
  void putDown(int object, const Eigen::Vector3d& effectorTarget, const Intent& intent);
  void hang(int object, int hook, const Intent& intent);
  void rotate(int object, double degrees, const Intent& intent);

  std::vector<PlanObject> objects_;
  Limits limits_;
  OfflinePlannerOptions options_;
  json steps_ = json::array();
  std::vector<std::string> issues_;
  std::optional<int> held_;
  std::optional<Eigen::Vector3d> last_;  // where the last move_to went
};

bool PlanWriter::reachable(const Eigen::Vector3d& p, const std::string& what, const Intent& intent) {
  if (inSafeZone(p)) return true;
  issue(what + " " + pointText(p) + " lies outside the safe zone " + pointText(limits_.safeMin) + " to " +
        pointText(limits_.safeMax) + "; skipped '" + intent.clause + "'");
  return false;
}

// Things carried by a handle or band on top are grasped 1 cm below their top, over the middle of
// their extent (the headphone's bridge, the stand's hook); everything else at its marker.
Eigen::Vector3d PlanWriter::graspPoint(int object) const {
  const PlanObject& o = objects_[object];
  if (!o.hasExtent || !graspedAtTop(o.name)) return o.position;
  return {(o.min.x() + o.max.x()) / 2, (o.min.y() + o.max.y()) / 2, std::max(o.min.z(), o.max.z() - 0.01)};
}

// "Place X at P": P is where X's grasp point goes, unless P lies at the height of X's bottom (a
// spot on the table), in which case X is set down with its bottom centre at P.
Eigen::Vector3d PlanWriter::effectorForPlace(int object, const Eigen::Vector3d& point) const {
  const PlanObject& o = objects_[object];
  if (!o.hasExtent || std::fabs(point.z() - o.min.z()) > 0.02) return point;
  const Eigen::Vector3d bottom((o.min.x() + o.max.x()) / 2, (o.min.y() + o.max.y()) / 2, o.min.z());
  return point + (graspPoint(object) - bottom) + Eigen::Vector3d(0, 0, options_.placeClearanceM);
}

// Where the gripper releases X beside Y: to Y's left or right (whichever side lies in the safe
// zone, left first), 3 cm of air between their extents, X's bottom at Y's bottom.
Eigen::Vector3d PlanWriter::besidePoint(int object, int neighbour) const {
  const PlanObject& o = objects_[object];
  const PlanObject& n = objects_[neighbour];
  const double halfX = o.hasExtent ? (o.max.y() - o.min.y()) / 2 : 0.04;
  const double halfN = n.hasExtent ? (n.max.y() - n.min.y()) / 2 : 0.04;
  const double centreY = n.hasExtent ? (n.min.y() + n.max.y()) / 2 : n.position.y();
  const double centreX = n.hasExtent ? (n.min.x() + n.max.x()) / 2 : n.position.x();
  const double gripAboveBottom = graspPoint(object).z() - (o.hasExtent ? o.min.z() : o.position.z());
  const double floor = n.hasExtent ? n.min.z() : o.hasExtent ? o.min.z() : o.position.z();
  const double gap = halfX + halfN + 0.03;
  Eigen::Vector3d target(centreX, centreY + gap, floor + gripAboveBottom + options_.placeClearanceM);
  if (!inSafeZone(target)) target.y() = centreY - gap;
  return target;
}

// Where the gripper comes down to a release from: the approach height above the target, or
// higher, so that the carried object's lowest point (from its measured extent, which the prompt
// states) passes kCarryClearanceM over every other object near the way there.
Eigen::Vector3d PlanWriter::carryApproach(int object, const Eigen::Vector3d& target) const {
  Eigen::Vector3d a = above(target);
  const PlanObject& o = objects_[object];
  if (!o.hasExtent) return a;
  const Eigen::Vector3d grip = graspPoint(object);
  const double depth = std::max(0.0, grip.z() - o.min.z());
  auto centre = [](const PlanObject& p) -> Eigen::Vector2d {
    return p.hasExtent ? Eigen::Vector2d((p.min + p.max).head<2>() / 2) : Eigen::Vector2d(p.position.head<2>());
  };
  auto radius = [](const PlanObject& p) { return p.hasExtent ? (p.max - p.min).head<2>().norm() / 2 : 0.05; };
  const double reach = (centre(o) - grip.head<2>()).norm() + radius(o);
  const Eigen::Vector2d from = grip.head<2>(), to = target.head<2>();
  double tallest = 0;
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    if (static_cast<int>(i) == object) continue;
    const PlanObject& other = objects_[i];
    const Eigen::Vector2d c = centre(other), ab = to - from;
    const double t = ab.squaredNorm() > 0 ? std::clamp((c - from).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
    if ((c - (from + t * ab)).norm() >= reach + radius(other) + kCarryClearanceM) continue;
    tallest = std::max(tallest, other.hasExtent ? other.max.z() : other.position.z());
  }
  a.z() = std::min(limits_.safeMax.z(), std::max(a.z(), tallest + depth + kCarryClearanceM));
  return a;
}

bool PlanWriter::pick(int object, const Intent& intent) {
  if (held_ && *held_ == object) return true;
  const PlanObject& o = objects_[object];
  if (held_) {
    issue("cannot pick the " + o.name + " while holding the " + objects_[*held_].name + "; skipped '" + intent.clause + "'");
    return false;
  }
  const Eigen::Vector3d grip = graspPoint(object);
  if (!reachable(grip, "the " + o.name + " at", intent)) return false;
  // A re-plan may start where the executed steps left the open gripper (startAt, before any step
  // of its own): at the grasp point already (then it only closes), or above it (straight down).
  const bool resumed = last_ && steps_.empty();
  const bool atGrip = resumed && (*last_ - grip).norm() < kSamePlaceM;
  const bool aboveGrip = resumed && (*last_ - above(grip)).norm() < kSamePlaceM;
  if (!atGrip && !aboveGrip) travelTo(above(grip));
  if (!atGrip) moveTo(grip);
  if (o.fragile) {
    // A fragile object gets the gentler force explicitly; grasp('name') leaves it to the gripper.
    step("grasp(" + formatGeneral(std::min(limits_.fragileForce, limits_.maxForce)) + ")");
  } else {
    std::string name = o.name;
    name.erase(std::remove(name.begin(), name.end(), '\''), name.end());  // keep the action parseable
    step("grasp('" + name + "')");
  }
  moveTo(above(grip));
  held_ = object;
  return true;
}

void PlanWriter::putDown(int object, const Eigen::Vector3d& effectorTarget, const Intent& intent) {
  if (!reachable(effectorTarget, "the target", intent)) return;
  const Eigen::Vector3d grip = graspPoint(object);
  const Eigen::Vector3d approach = carryApproach(object, effectorTarget);
  if (!pick(object, intent)) return;
  travelTo(approach);
  moveTo(effectorTarget);
  step("release()");
  moveTo(above(effectorTarget));
  held_.reset();
  const Eigen::Vector3d shift = effectorTarget - grip;
  objects_[object].position += shift;
  objects_[object].min += shift;
  objects_[object].max += shift;
}

void PlanWriter::hang(int object, int hook, const Intent& intent) {
  const PlanObject& h = objects_[hook];
  if (h.hasExtent) {
    // Release the grasp point (the bridge) 1 cm above the top of the hook, over its middle.
    const Eigen::Vector3d onHook((h.min.x() + h.max.x()) / 2, (h.min.y() + h.max.y()) / 2,
                                 h.max.z() + options_.placeClearanceM);
    putDown(object, onHook, intent);
    return;
  }
  const Eigen::Vector3d hookPoint = h.position;
  const Eigen::Vector3d dropped = hookPoint - Eigen::Vector3d(0, 0, options_.hangDropM);
  const Eigen::Vector3d approach = carryApproach(object, hookPoint);
  if (!reachable(dropped, "the hook point", intent) || !pick(object, intent)) return;
  travelTo(approach);
  moveTo(hookPoint);
  moveTo(dropped);
  step("release()");
  // Back away towards the base before rising, so the gripper does not lift the object off again.
  Eigen::Vector3d back = dropped - Eigen::Vector3d(options_.approachHeightM, 0, 0);
  back.x() = std::max(back.x(), limits_.safeMin.x());
  moveTo(back);
  moveTo(above(back));
  held_.reset();
  objects_[object].position = dropped;
}

void PlanWriter::rotate(int object, double degrees, const Intent& intent) {
  if (std::fabs(degrees) > 360) {
    issue("a rotation of " + number(degrees) + " degrees is more than a full turn; skipped '" + intent.clause + "'");
    return;
  }
  const std::string angle = formatGeneral(degrees);
  if (held_ && *held_ == object) {
    step("rotate(" + angle + ")");
    return;
  }
  if (!pick(object, intent)) return;
  step(std::string("rotate(") + angle + ")");
  const Eigen::Vector3d home = graspPoint(object);
  moveTo(home);
  step("release()");
  moveTo(above(home));
  held_.reset();
}

void PlanWriter::run(const Intent& intent) {
  switch (intent.kind) {
    case IntentKind::Pick: pick(intent.object, intent); break;
    case IntentKind::PlaceAt: putDown(intent.object, effectorForPlace(intent.object, intent.point), intent); break;
    case IntentKind::MoveBy: putDown(intent.object, graspPoint(intent.object) + intent.point, intent); break;
    case IntentKind::PlaceNear:
      putDown(intent.object, besidePoint(intent.object, intent.target), intent);
      break;
    case IntentKind::Hang: hang(intent.object, intent.target, intent); break;
    case IntentKind::Rotate: rotate(intent.object, intent.degrees, intent); break;
    case IntentKind::PutOn: {
      const PlanObject& o = objects_[intent.object];
      const PlanObject& base = objects_[intent.target];
      const double top = base.hasExtent ? base.max.z() : base.position.z();
      const double markerAboveBottom = o.hasExtent ? o.position.z() - o.min.z() : 0.0;
      // Over Y's marker with the grip (for most objects the marker itself), X's bottom just above Y's top.
      const double markerZ = top + markerAboveBottom + options_.placeClearanceM;
      const Eigen::Vector3d target(base.position.x(), base.position.y(),
                                   markerZ + (graspPoint(intent.object).z() - o.position.z()));
      putDown(intent.object, target, intent);
      break;
    }
    case IntentKind::Release:
      if (!held_) issue("'" + intent.clause + "' asks to release, but nothing is held; skipped");
      else step("release()"), held_.reset();
      break;
    case IntentKind::MoveTo:
      if (reachable(intent.point, "the position", intent)) moveTo(intent.point);
      break;
  }
}

json PlanWriter::answer(const std::vector<PlanObject>& initial) const {
  json objects = json::array();
  for (const auto& o : initial) objects.push_back({{"name", o.name}, {"position", pointJson(o.position)}});
  json issues = json::array();
  for (const auto& i : issues_) issues.push_back(i);
  const bool complete = issues_.empty() && !steps_.empty();
  return {{"scene_description", {{"objects", objects}}}, {"task_steps", steps_}, {"issues", issues},
          {"flag", complete ? 1 : 0}};
}

}  // namespace

Result<json> planOffline(const json& context, const OfflinePlannerOptions& options) {
  if (!context.is_object()) return makeError("the offline planner needs a request context (task and scene objects)");
  if (!context.contains("task") || !context["task"].is_string())
    return makeError("the offline planner needs the task text in the request context");
  auto objects = readObjects(context);
  if (!objects) return Error{objects.error()};
  std::vector<std::string> names;
  std::vector<int> labels;
  for (const auto& o : *objects) names.push_back(o.name), labels.push_back(o.label);
  const ParsedTask task = parseTask(context["task"].get<std::string>(), names, labels);
  PlanWriter writer(*objects, readLimits(context), options);
  const json start = context.value("start_state", json());
  if (start.is_object()) {
    Eigen::Vector3d effector;
    if (!readVector(start.value("effector_position", json()), effector))
      return makeError("the request context's start_state has no effector_position [x, y, z]");
    int held = -1;
    const std::string name = start.value("held", json()).is_string() ? start["held"].get<std::string>() : std::string();
    if (!name.empty()) {
      for (std::size_t i = 0; i < objects->size() && held < 0; ++i)
        if ((*objects)[i].name == name) held = static_cast<int>(i);
      if (held < 0) return makeError("the request context's start_state holds '" + name + "', which is not among the objects");
    }
    writer.startAt(held, effector);
  }
  for (const auto& intent : task.intents) writer.run(intent);
  for (const auto& problem : task.problems) writer.issue("offline planner: " + problem);
  if (!task.problems.empty()) writer.issue("the offline planner understands: " + supportedTaskPatterns());
  return writer.answer(*objects);
}

Result<ChatReply> OfflinePlanner::chat(const ChatRequest& request, const CancelFlag* cancel) {
  const auto started = std::chrono::steady_clock::now();
  if (cancel && cancel->load()) return makeError("cancelled: the offline planner was cancelled");
  if (request.context.is_object() && request.context.value("kind", "") == "supervisor")
    return makeError("the offline planner only plans; it cannot supervise a plan (choose a model backend for the supervisor)");
  auto plan = planOffline(request.context, options_);
  if (!plan) return Error{plan.error()};
  ChatReply reply;
  reply.backend = name();
  reply.model = model();
  reply.request = request.context;
  reply.raw = plan->dump(2);
  auto check = interpretAnswer(reply.raw, request.responseSchema, "the offline planner");
  reply.parsed = std::move(check.parsed);
  reply.answerError = std::move(check.error);
  reply.latencyMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  return reply;
}

}  // namespace gw::models
