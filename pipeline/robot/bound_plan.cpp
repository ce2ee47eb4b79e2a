#include "robot/bound_plan.h"

#include "core/numbers.h"

namespace gw::robot {

namespace {

std::string num(double v) { return formatShortest(v); }

std::string vec(const Eigen::Vector3d& v) {
  return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]";
}

// Object names go between single quotes; one holding a quote or backslash is written with double
// quotes, which the grammar also reads.
std::string quoted(const std::string& s) {
  return s.find('\'') == std::string::npos ? "'" + s + "'" : "\"" + s + "\"";
}

bool sameOptional(const std::optional<double>& a, const std::optional<double>& b) {
  return a.has_value() == b.has_value() && (!a || *a == *b);
}

bool sameAction(const plan::Action& a, const plan::Action& b) {
  if (a.kind != b.kind || a.object != b.object || a.approach != b.approach) return false;
  if (a.position.has_value() != b.position.has_value() || (a.position && *a.position != *b.position))
    return false;
  if (!sameOptional(a.forceN, b.forceN) || !sameOptional(a.speed, b.speed) ||
      !sameOptional(a.approachDistance, b.approachDistance))
    return false;
  if (a.rotation.has_value() != b.rotation.has_value()) return false;
  if (!a.rotation) return true;
  const plan::Rotation& r = *a.rotation;
  const plan::Rotation& s = *b.rotation;
  if (r.axisAngle != s.axisAngle) return false;
  // The grammar normalises an axis, so a unit axis may come back a rounding step away.
  return r.axisAngle ? (r.axis - s.axis).norm() <= 1e-12 && r.angleDeg == s.angleDeg
                     : r.rollDeg == s.rollDeg && r.pitchDeg == s.pitchDeg && r.yawDeg == s.yawDeg;
}

}  // namespace

std::string canonicalActionText(const plan::Action& a) {
  std::vector<std::string> args;
  switch (a.kind) {
    case plan::ActionKind::MoveTo:
      args.push_back(a.position ? vec(*a.position) : quoted(a.object));
      break;
    case plan::ActionKind::Grasp:
      if (!a.object.empty()) args.push_back(quoted(a.object));
      if (a.forceN) args.push_back("force=" + num(*a.forceN));
      break;
    case plan::ActionKind::Release:
      if (!a.object.empty()) args.push_back(quoted(a.object));
      break;
    case plan::ActionKind::Rotate:
      if (a.rotation && a.rotation->axisAngle) {
        args.push_back("axis=" + vec(a.rotation->axis));
        args.push_back("angle=" + num(a.rotation->angleDeg));
      } else if (a.rotation) {
        args.push_back("roll=" + num(a.rotation->rollDeg));
        args.push_back("pitch=" + num(a.rotation->pitchDeg));
        args.push_back("yaw=" + num(a.rotation->yawDeg));
      }
      break;
  }
  if (a.speed) args.push_back("speed=" + num(*a.speed));
  if (!a.approach.empty()) args.push_back("approach=" + quoted(a.approach));
  if (a.approachDistance) args.push_back("approach=" + num(*a.approachDistance));
  std::string out = std::string(plan::actionKindName(a.kind)) + "(";
  for (std::size_t i = 0; i < args.size(); ++i) out += (i ? ", " : "") + args[i];
  return out + ")";
}

Result<std::vector<BoundStep>> bindSteps(const plan::Plan& plan, const plan::Scene& scene) {
  if (plan.steps.empty()) return makeError("the plan has no steps");
  std::vector<BoundStep> out;
  for (const auto& step : plan.steps) {
    const std::string where = "step " + step.id;
    if (!step.parse.ok())
      return makeError(where + " is not an action of the plan language: " +
                       (step.parse.error ? step.parse.error->message : std::string("unparsed")));
    plan::Action action = *step.parse.action;
    BoundStep b;
    b.id = step.id;
    b.written = step.actionText;
    if (action.kind == plan::ActionKind::MoveTo) {
      if (!action.position) {
        const int i = scene.find(action.object);
        if (i < 0)
          return makeError(where + ": move_to names '" + action.object + "', which is not in the scene");
        action.position = scene.objects[static_cast<std::size_t>(i)].marker;
        action.object.clear();
      }
      b.target = action.position;
    }
    b.canonical = canonicalActionText(action);
    const plan::ActionParse back = plan::parseAction(b.canonical);
    if (!back.ok() || !sameAction(*back.action, action))
      return makeError(where + ": its action does not read back the same from its canonical text '" +
                       b.canonical + "'; refusing to approve what could run differently");
    out.push_back(std::move(b));
  }
  return out;
}

plan::Plan boundPlan(const plan::Plan& plan, const std::vector<BoundStep>& steps) {
  plan::Plan out = plan;
  for (std::size_t i = 0; i < out.steps.size() && i < steps.size(); ++i) {
    out.steps[i].actionText = steps[i].canonical;
    out.steps[i].parse = plan::parseAction(steps[i].canonical);
  }
  return out;
}

nlohmann::json toJson(const std::vector<BoundStep>& steps) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& s : steps) {
    nlohmann::json j = {{"step_id", s.id}, {"action", s.written}, {"canonical", s.canonical}};
    if (s.target) j["target"] = {s.target->x(), s.target->y(), s.target->z()};
    out.push_back(std::move(j));
  }
  return out;
}

}  // namespace gw::robot
