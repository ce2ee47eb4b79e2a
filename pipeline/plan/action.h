// The plan language: the robot actions a model may write (move_to, grasp, release, rotate) and a
// hand-written recursive-descent parser for them. Action text is data; nothing is ever evaluated.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>

namespace gw::plan {

// Accepted forms (numbers may carry a unit right after them; defaults in brackets):
//   move_to([x, y, z]) | move_to(x, y, z) | moveTo(...) | move_to('object')   lengths [m], cm, mm
//   grasp('object') | grasp(force) | grasp('object', force)                   force [N]
//   release() | release('object')
//   rotate(angle)                  about the tool z axis (yaw)                angles [deg], rad
//   rotate(axis, angle)            axis 'x' | 'y' | 'z' | 'roll' | 'pitch' | 'yaw' or [ax, ay, az]
//   rotate(roll, pitch, yaw) | rotate([roll, pitch, yaw])
// Named parameters: force= (grasp), speed= [m/s] (all but release), approach= (move_to, grasp:
// 'top' | 'side' | 'front' | 'back' | 'left' | 'right' or a distance), object= (grasp),
// roll= pitch= yaw= axis= angle= (rotate). Strings take '...', "..." or typographic quotes; a
// bare identifier is read as a name. A trailing ';' and a '#' or '//' comment are ignored.
enum class ActionKind { MoveTo, Grasp, Release, Rotate };

struct Rotation {
  bool axisAngle = false;  // true: axis + angleDeg; false: roll, pitch, yaw
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double angleDeg = 0;
  double rollDeg = 0, pitchDeg = 0, yawDeg = 0;
};

struct Action {
  ActionKind kind = ActionKind::MoveTo;
  std::string function;                     // as written, e.g. "moveTo"
  std::optional<Eigen::Vector3d> position;  // move_to target, metres in the base frame
  std::string object;                       // move_to / grasp / release object name
  std::optional<double> forceN;
  std::optional<double> speed;        // m/s
  std::string approach;               // a named direction, empty when none or a distance
  std::optional<double> approachDistance;  // metres
  std::optional<Rotation> rotation;
};

// Why a step's text is not an action. `kind` is one of: syntax, unknown_function,
// argument_count, argument_type, unknown_parameter.
struct ParseError {
  std::string kind;
  int column = 1;  // 1-based position in the action text
  std::string message;
};

struct ActionParse {
  std::optional<Action> action;
  std::optional<ParseError> error;
  bool ok() const { return action.has_value(); }
};

constexpr std::size_t kMaxActionChars = 2000;

ActionParse parseAction(const std::string& text);

const char* actionKindName(ActionKind kind);  // "move_to", "grasp", "release", "rotate"
// The canonical text of an action, e.g. "grasp('mug', force=4)"; parses back to the same action.
std::string formatAction(const Action& action);

}  // namespace gw::plan
