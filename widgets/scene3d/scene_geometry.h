// What the 3D view draws, worked out without VTK: the frame's points in the robot base frame with
// their colour, confidence and height; the markers; the planned path through the move_to targets
// with step numbers, the gripper state at each target, and the segments the verifier flagged.
#pragma once

#include "plan/plan_draft.h"
#include "session/scene_state.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace gw::ui {

enum class CloudColoring { Rgb, Confidence, Height };

struct CloudPoints {
  std::vector<Eigen::Vector3f> base;
  std::vector<std::array<std::uint8_t, 3>> rgb;
  std::vector<float> confidence;  // NaN where none was computed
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
};

struct SceneGeometry {
  CloudPoints cloud;
  std::vector<MarkerGlyph> markers;
  std::vector<Waypoint> path;
  std::optional<Eigen::Vector3d> start;  // the effector before the first move, when known
};

// At most `maxPoints` points, taken on a regular pixel grid.
CloudPoints cloudPoints(const SceneState& scene, std::size_t maxPoints = 150000);
std::vector<Waypoint> planPath(const PlanDraft& draft);
SceneGeometry sceneGeometry(const SceneState* scene, const PlanDraft* draft, std::size_t maxPoints = 150000);

// The colour of point i under a colouring.
std::array<std::uint8_t, 3> pointColour(const CloudPoints& cloud, std::size_t i, CloudColoring coloring);

}  // namespace gw::ui
