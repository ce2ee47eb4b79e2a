// What the 3D view draws, worked out without VTK: the frame's points in the robot base frame with
// their colour, confidence and height; the markers; the planned path through the move_to targets
// with step numbers, the gripper state at each target, and the segments the verifier flagged; and
// the arm as simple shapes (link cylinders, joint spheres, fingers, the held object).
#pragma once

#include "document/plan_draft.h"
#include "plan/scene.h"
#include "robot/sim_arm.h"
#include "document/scene_state.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace gw::document {

// Sensor: which sensor gave each point (RGB-D + LiDAR frames; projection/fusion.h), sensorColour's.
enum class CloudColoring { Rgb, Confidence, Height, Sensor };

struct CloudPoints {
  std::vector<Eigen::Vector3f> base;
  std::vector<std::array<std::uint8_t, 3>> rgb;
  std::vector<float> confidence;  // NaN where none was computed
  std::vector<std::uint8_t> sensor;  // projection::PointSensor per point
  float minHeight = 0, maxHeight = 0;
};

struct MarkerGlyph {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::string label;
  bool corrected = false;
  int objectIndex = -1;
};

struct Waypoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::size_t row = 0;       // the plan step (0-based) whose move_to ends here
  bool gripperClosed = false;
  bool flagged = false;      // the verifier found the path into it too close to an obstacle
  std::string finding;       // that finding's message
  // The nearest obstacle the motion into it passes (the verifier's swept hand and held object),
  // when one lies within the clearance: "0.034 m: gripper's palm to stand".
  std::optional<double> clearanceM;
  std::string clearance;
  // A collision on the motion into it: the tool poses along that motion, 2 cm apart, so that the
  // view can draw the hand's swept volume (plan/gripper.h's boxes at `opening`).
  std::vector<Eigen::Isometry3d> swept;
  double opening = 0.08;
  // False for a move_to the simulated robot never gets to (an earlier step stops it, or this one
  // is refused): drawn at its planned target, marked so, instead of where the arm last was.
  bool reached = true;
};

struct SceneGeometry {
  CloudPoints cloud;
  std::vector<MarkerGlyph> markers;
  std::vector<Waypoint> path;
  std::optional<Eigen::Vector3d> start;  // the effector before the first move, when known
  // The box the segmenter looked for objects in (base frame), when it used one.
  std::optional<segmentation::WorkspaceBox> workspace;
};

// At most `maxPoints` points, taken on a regular pixel grid.
CloudPoints cloudPoints(const SceneState& scene, std::size_t maxPoints = 150000);
std::vector<Waypoint> planPath(const PlanDraft& draft);
SceneGeometry sceneGeometry(const SceneState* scene, const PlanDraft* draft, std::size_t maxPoints = 150000);

// The arm as the 3D view draws it, every pose in the robot base frame.
struct ArmGlyph {
  std::vector<Eigen::Isometry3d> linkFrames;  // base, links..., tcp (robot::ArmModel::linkFrames)
  double gripperOpening = 0;                  // m between the fingers
  std::optional<Eigen::Vector3d> heldPosition;  // the held object's marker, now
  // The held object's box relative to its marker (extent minus marker), so that it can be drawn
  // wherever the marker has been carried; without it the object shows as a small sphere.
  std::optional<plan::Box> heldExtent;
};

// One simple shape of the arm. Cylinders run from `from` to `to`; spheres sit at `from`; boxes
// are `size` long along the axes of `pose`, centred on its origin.
struct ArmSegment {
  enum class Part { Link, Joint, Palm, Finger, Held };
  enum class Shape { Cylinder, Sphere, Box };
  Part part = Part::Link;
  Shape shape = Shape::Cylinder;
  Eigen::Vector3d from = Eigen::Vector3d::Zero(), to = Eigen::Vector3d::Zero();
  double radius = 0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
};

constexpr std::size_t kMaxArmFrames = 64;  // more is not an arm: nothing is drawn
constexpr double kFingerThickness = 0.012;  // m along the tcp y axis
constexpr double kFingerLength = 0.045;     // m back from the fingertips along the tcp -z axis

// Cylinders from each frame origin to the next (zero-length ones skipped), spheres at the joints
// between them, two finger boxes whose inner faces are gripperOpening apart along the tcp y axis
// on a palm bar, and the held object. Non-finite frames break the chain there; an empty glyph gives nothing.
std::vector<ArmSegment> armSegments(const ArmGlyph& arm);

// The glyph of a simulated arm's state; the held object's extent comes from `scene` (by name).
ArmGlyph armGlyph(const robot::ArmState& state, const plan::Scene& scene);

// The colour of each sensor's points in both views: depth camera blue, LiDAR orange, points
// densified around LiDAR points yellow, none grey. `sensor` is a projection::PointSensor.
std::array<std::uint8_t, 3> sensorColour(std::uint8_t sensor);

// The colour of point i under a colouring.
std::array<std::uint8_t, 3> pointColour(const CloudPoints& cloud, std::size_t i, CloudColoring coloring);

}  // namespace gw::document
