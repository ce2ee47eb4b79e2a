// Binds a parsed call to one of the four actions, checking argument count, types and units.
#include "plan/action.h"

#include "core/text.h"
#include "plan/action_syntax.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

namespace gw::plan {

namespace {

using syntax::Argument;
using syntax::Call;
using syntax::Unit;
using syntax::Value;

std::string normalizedFunction(const std::string& name) {
  std::string out;
  for (char c : name)
    if (c != '_') out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

const char* unitName(Unit u) {
  switch (u) {
    case Unit::Length: return "a length";
    case Unit::Force: return "a force";
    case Unit::Angle: return "an angle";
    case Unit::Speed: return "a speed";
    case Unit::None: return "a plain number";
  }
  return "a number";
}

std::string describe(const Value& v) {
  switch (v.type) {
    case Value::Type::String: return "the string '" + v.text + "'";
    case Value::Type::Name: return "the name '" + v.text + "'";
    case Value::Type::List: return "a list of " + std::to_string(v.items.size());
    case Value::Type::Number: break;
  }
  std::ostringstream os;
  os << "the number " << v.number;
  if (!v.unitText.empty()) os << " " << v.unitText;
  return os.str();
}

class Binder {
 public:
  explicit Binder(const Call& call) : call_(call) {
    for (const Argument& a : call.args) (a.name.empty() ? positional_ : named_).push_back(&a);
  }

  ActionParse bind() {
    const std::string fn = normalizedFunction(call_.function);
    action_.function = call_.function;
    bool ok = false;
    if (fn == "moveto") ok = bindMoveTo();
    else if (fn == "grasp") ok = bindGrasp();
    else if (fn == "release") ok = bindRelease();
    else if (fn == "rotate") ok = bindRotate();
    else
      ok = fail("unknown_function", call_.column,
                "unknown function '" + call_.function +
                    "': the allowed actions are move_to, grasp, release and rotate");
    ActionParse out;
    if (ok) out.action = action_;
    else out.error = error_;
    return out;
  }

 private:
  const Call& call_;
  std::vector<const Argument*> positional_, named_;
  Action action_;
  ParseError error_;

  bool fail(const std::string& kind, int column, const std::string& message) {
    error_ = ParseError{kind, column, message};
    return false;
  }
  bool countError(const std::string& usage) {
    return fail("argument_count", call_.column,
                call_.function + " takes " + usage + ", found " +
                    std::to_string(positional_.size()) + " positional argument(s)");
  }

  bool checkNames(const std::set<std::string>& allowed) {
    std::set<std::string> seen;
    for (const Argument* a : named_) {
      if (!allowed.count(a->name)) {
        std::string list;
        for (const auto& n : allowed) list += (list.empty() ? "" : ", ") + n;
        return fail("unknown_parameter", a->column,
                    "unknown parameter '" + a->name + "' for " + call_.function +
                        (list.empty() ? " (it takes none)" : " (known: " + list + ")"));
      }
      if (!seen.insert(a->name).second)
        return fail("unknown_parameter", a->column, "parameter '" + a->name + "' given twice");
    }
    return true;
  }
  const Argument* namedArg(const std::string& name) const {
    for (const Argument* a : named_)
      if (a->name == name) return a;
    return nullptr;
  }

  bool number(const Value& v, Unit allowed, const std::string& what, double& out) {
    if (v.type != Value::Type::Number)
      return fail("argument_type", v.column,
                  what + " must be a number, found " + describe(v));
    if (v.unit != Unit::None && v.unit != allowed)
      return fail("argument_type", v.column,
                  what + " must be " + unitName(allowed) + ", found " + describe(v) + " (" +
                      unitName(v.unit) + ")");
    out = v.number;
    return true;
  }
  bool vector3(const Value& v, Unit allowed, const std::string& what, Eigen::Vector3d& out) {
    if (v.type != Value::Type::List || v.items.size() != 3)
      return fail(v.type == Value::Type::List ? "argument_count" : "argument_type", v.column,
                  what + " must be a list of 3 numbers, found " + describe(v));
    for (int k = 0; k < 3; ++k)
      if (!number(v.items[static_cast<std::size_t>(k)], allowed, what, out[k])) return false;
    return true;
  }
  static bool isName(const Value& v) {
    return v.type == Value::Type::String || v.type == Value::Type::Name;
  }

  bool bindSpeedAndApproach() {
    if (const Argument* a = namedArg("speed")) {
      double s = 0;
      if (!number(a->value, Unit::Speed, "speed", s)) return false;
      action_.speed = s;
    }
    if (const Argument* a = namedArg("approach")) {
      if (isName(a->value)) {
        action_.approach = a->value.text;
      } else {
        double d = 0;
        if (!number(a->value, Unit::Length, "approach", d)) return false;
        action_.approachDistance = d;
      }
    }
    return true;
  }

  bool bindMoveTo() {
    action_.kind = ActionKind::MoveTo;
    if (!checkNames({"speed", "approach", "x", "y", "z", "position", "target"})) return false;
    if (!bindSpeedAndApproach()) return false;
    Eigen::Vector3d p;
    const char* usage = "a position [x, y, z], three numbers x, y, z or an object name";
    const bool namedTarget = namedArg("position") || namedArg("target") || namedArg("x") ||
                             namedArg("y") || namedArg("z");
    if (!positional_.empty() && namedTarget)
      return fail("argument_count", call_.column, "the target position is given twice");
    if (positional_.size() == 3) {
      for (int k = 0; k < 3; ++k)
        if (!number(positional_[static_cast<std::size_t>(k)]->value, Unit::Length, "a coordinate",
                    p[k]))
          return false;
      action_.position = p;
      return true;
    }
    const Argument* single = positional_.size() == 1 ? positional_[0] : nullptr;
    if (!single) single = namedArg("position") ? namedArg("position") : namedArg("target");
    if (single && positional_.size() <= 1) {
      const Value& v = single->value;
      if (isName(v)) {
        action_.object = v.text;
        return true;
      }
      if (v.type == Value::Type::Number) return countError(usage);
      if (!vector3(v, Unit::Length, "the position", p)) return false;
      action_.position = p;
      return true;
    }
    if (positional_.empty() && namedArg("x") && namedArg("y") && namedArg("z")) {
      const char* axes[] = {"x", "y", "z"};
      for (int k = 0; k < 3; ++k)
        if (!number(namedArg(axes[k])->value, Unit::Length, axes[k], p[k])) return false;
      action_.position = p;
      return true;
    }
    return countError(usage);
  }

  bool bindGrasp() {
    action_.kind = ActionKind::Grasp;
    if (!checkNames({"force", "object", "speed", "approach"})) return false;
    if (!bindSpeedAndApproach()) return false;
    if (positional_.size() > 2) return countError("an object name and/or a force");
    for (const Argument* a : positional_) {
      if (isName(a->value)) {
        if (!action_.object.empty()) return countError("one object name and/or one force");
        action_.object = a->value.text;
      } else {
        if (action_.forceN) return countError("one object name and/or one force");
        double f = 0;
        if (!number(a->value, Unit::Force, "the grip force", f)) return false;
        action_.forceN = f;
      }
    }
    if (const Argument* a = namedArg("force")) {
      if (action_.forceN) return fail("argument_count", a->column, "the force is given twice");
      double f = 0;
      if (!number(a->value, Unit::Force, "force", f)) return false;
      action_.forceN = f;
    }
    if (const Argument* a = namedArg("object")) {
      if (!action_.object.empty())
        return fail("argument_count", a->column, "the object is given twice");
      if (!isName(a->value))
        return fail("argument_type", a->value.column,
                    "object must be a name, found " + describe(a->value));
      action_.object = a->value.text;
    }
    return true;
  }

  bool bindRelease() {
    action_.kind = ActionKind::Release;
    if (!checkNames({})) return false;
    if (positional_.size() > 1) return countError("no argument or an object name");
    if (positional_.size() == 1) {
      if (!isName(positional_[0]->value))
        return fail("argument_type", positional_[0]->value.column,
                    "release takes no argument or an object name, found " +
                        describe(positional_[0]->value));
      action_.object = positional_[0]->value.text;
    }
    return true;
  }

  bool axisFrom(const Value& v, Eigen::Vector3d& axis) {
    if (isName(v)) {
      static const std::map<std::string, Eigen::Vector3d> axes = {
          {"x", Eigen::Vector3d::UnitX()},    {"y", Eigen::Vector3d::UnitY()},
          {"z", Eigen::Vector3d::UnitZ()},    {"roll", Eigen::Vector3d::UnitX()},
          {"pitch", Eigen::Vector3d::UnitY()}, {"yaw", Eigen::Vector3d::UnitZ()}};
      const std::string key = lower(v.text);
      const auto it = axes.find(key);
      if (it == axes.end())
        return fail("argument_type", v.column,
                    "unknown axis '" + v.text + "' (use x, y, z, roll, pitch, yaw or [ax, ay, az])");
      axis = it->second;
      return true;
    }
    if (!vector3(v, Unit::None, "the axis", axis)) return false;
    // stableNorm: a component near the double range (1e308) must not overflow the length.
    const double length = axis.stableNorm();
    if (!(length >= 1e-9)) return fail("argument_type", v.column, "the axis must not be zero");
    // An axis already of unit length to the canonical text's 6 digits is kept as written, so
    // that formatAction's text parses back to exactly the same text.
    if (std::abs(length - 1.0) > 1e-6) axis /= length;
    return true;
  }

  bool bindRotate() {
    action_.kind = ActionKind::Rotate;
    if (!checkNames({"roll", "pitch", "yaw", "axis", "angle", "speed"})) return false;
    if (!bindSpeedAndApproach()) return false;
    Rotation r;
    const std::size_t n = positional_.size();
    if (n == 1 && positional_[0]->value.type == Value::Type::List) {
      Eigen::Vector3d rpy;
      if (!vector3(positional_[0]->value, Unit::Angle, "roll, pitch, yaw", rpy)) return false;
      r.rollDeg = rpy.x(), r.pitchDeg = rpy.y(), r.yawDeg = rpy.z();
    } else if (n == 1) {
      r.axisAngle = true;
      if (!number(positional_[0]->value, Unit::Angle, "the angle", r.angleDeg)) return false;
    } else if (n == 2) {
      r.axisAngle = true;
      if (!axisFrom(positional_[0]->value, r.axis)) return false;
      if (!number(positional_[1]->value, Unit::Angle, "the angle", r.angleDeg)) return false;
    } else if (n == 3) {
      double* out[] = {&r.rollDeg, &r.pitchDeg, &r.yawDeg};
      for (std::size_t k = 0; k < 3; ++k)
        if (!number(positional_[k]->value, Unit::Angle, "an angle", *out[k])) return false;
    } else if (n == 0) {
      if (!bindNamedRotation(r)) return false;
    } else {
      return countError("an angle, an axis and an angle, or roll, pitch and yaw");
    }
    if (n > 0 && (namedArg("roll") || namedArg("pitch") || namedArg("yaw") || namedArg("axis") ||
                  namedArg("angle")))
      return fail("argument_count", call_.column, "the rotation is given twice");
    action_.rotation = r;
    return true;
  }

  bool bindNamedRotation(Rotation& r) {
    if (const Argument* a = namedArg("angle")) {
      r.axisAngle = true;
      if (!number(a->value, Unit::Angle, "angle", r.angleDeg)) return false;
      if (const Argument* ax = namedArg("axis"))
        if (!axisFrom(ax->value, r.axis)) return false;
      if (namedArg("roll") || namedArg("pitch") || namedArg("yaw"))
        return fail("argument_count", call_.column,
                    "give either axis and angle or roll, pitch and yaw, not both");
      return true;
    }
    const char* names[] = {"roll", "pitch", "yaw"};
    double* out[] = {&r.rollDeg, &r.pitchDeg, &r.yawDeg};
    bool any = false;
    for (int k = 0; k < 3; ++k)
      if (const Argument* a = namedArg(names[k])) {
        any = true;
        if (!number(a->value, Unit::Angle, names[k], *out[k])) return false;
      }
    if (!any) return countError("an angle, an axis and an angle, or roll, pitch and yaw");
    return true;
  }
};

std::string number(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

}  // namespace

ActionParse parseAction(const std::string& text) {
  ActionParse out;
  if (text.size() > kMaxActionChars) {
    out.error = ParseError{"syntax", 1,
                           "the action text is " + std::to_string(text.size()) +
                               " characters long, more than the limit of " +
                               std::to_string(kMaxActionChars)};
    return out;
  }
  const syntax::SyntaxResult parsed = syntax::parseCall(text);
  if (!parsed.call) {
    out.error = parsed.error;
    return out;
  }
  return Binder(*parsed.call).bind();
}

const char* actionKindName(ActionKind kind) {
  switch (kind) {
    case ActionKind::MoveTo: return "move_to";
    case ActionKind::Grasp: return "grasp";
    case ActionKind::Release: return "release";
    case ActionKind::Rotate: return "rotate";
  }
  return "?";
}

std::string formatAction(const Action& a) {
  std::vector<std::string> args;
  auto quoted = [](const std::string& s) { return "'" + s + "'"; };
  switch (a.kind) {
    case ActionKind::MoveTo:
      if (a.position)
        args.push_back("[" + number(a.position->x()) + ", " + number(a.position->y()) + ", " +
                       number(a.position->z()) + "]");
      else
        args.push_back(quoted(a.object));
      break;
    case ActionKind::Grasp:
      if (!a.object.empty()) args.push_back(quoted(a.object));
      if (a.forceN) args.push_back("force=" + number(*a.forceN));
      break;
    case ActionKind::Release:
      if (!a.object.empty()) args.push_back(quoted(a.object));
      break;
    case ActionKind::Rotate:
      if (a.rotation && a.rotation->axisAngle) {
        const Eigen::Vector3d& ax = a.rotation->axis;
        args.push_back("[" + number(ax.x()) + ", " + number(ax.y()) + ", " + number(ax.z()) + "]");
        args.push_back(number(a.rotation->angleDeg));
      } else if (a.rotation) {
        args.push_back(number(a.rotation->rollDeg));
        args.push_back(number(a.rotation->pitchDeg));
        args.push_back(number(a.rotation->yawDeg));
      }
      break;
  }
  if (a.speed) args.push_back("speed=" + number(*a.speed));
  if (!a.approach.empty()) args.push_back("approach=" + quoted(a.approach));
  if (a.approachDistance) args.push_back("approach=" + number(*a.approachDistance));
  std::string out = std::string(actionKindName(a.kind)) + "(";
  for (std::size_t i = 0; i < args.size(); ++i) out += (i ? ", " : "") + args[i];
  return out + ")";
}

}  // namespace gw::plan
