// A synthetic work cell for one of the paper's four headphone tasks, posed from a seed: the
// table, a headphone (band with a graspable bridge, two ear cups), a headphone stand (base, post,
// hook), a user's hand for Task 4 and 0-4 distractors, with the task text, the goal, the
// reference plan and the named places the ROUGE-L tokens use. Pure geometry; rendering is in
// render.h, files in writer.h.
#pragma once

#include "worldgen/shapes.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace gw::worldgen {

struct CellObject {
  std::string name;
  int label = 0;  // 1.. in the label image; 0 is the table and the background
  bool fragile = false;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // object frame in the base frame
  std::vector<Shape> shapes;                               // base frame
  std::vector<Eigen::Vector3d> graspPoints;                // base frame
};

struct Place {
  std::string name;  // "above headphone", "hook", "destination", ...
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

struct Camera {
  int width = 640, height = 480;
  double fx = 525, fy = 525, cx = 319.5, cy = 239.5;
  Eigen::Isometry3d cameraToBase = Eigen::Isometry3d::Identity();  // optical frame: z ahead, y down
};

struct WorkCell {
  int task = 1;
  std::uint64_t seed = 0;
  int phrasing = 0;
  std::string taskText;
  std::vector<Shape> table;  // label 0: the table, the room's floor, walls and ceiling
  std::vector<CellObject> objects;
  Eigen::Vector3d hook = Eigen::Vector3d::Zero();  // top of the stand's hook where the scene starts
  std::optional<Eigen::Vector3d> destination;      // Task 2: the bridge's place; Task 3: the stand's base centre
  std::optional<Eigen::Vector3d> hand;             // Task 4: the top centre of the user's hand
  nlohmann::json goal;           // [{"kind": "hang"|"at"|"on", "object", "support"?, "point"?}]
  nlohmann::json referencePlan;  // the VLM plan format
  std::vector<Place> places;
  Camera camera;

  int find(const std::string& name) const;  // -1 when absent
};

// The task's phrasings; `makeWorkCell` picks one per seed.
std::vector<std::string> taskPhrasings(int task);

// Tasks 1-4 (docs/evaluation.md): 1 hang the headphone on the stand; 2 take it off the stand and
// place it at a location; 3 move the stand, then hang the headphone on it; 4 "I want to listen to
// music": the headphone into the user's hand. The same task and seed give the same cell.
WorkCell makeWorkCell(int task, std::uint64_t seed);

// Geometry constants the reference plan and the tests share.
inline constexpr double kApproachHeight = 0.10;  // above an object before going down to it
inline constexpr double kPlaceClearance = 0.01;  // released this far above where it rests
inline constexpr double kCarryClearance = 0.03;  // a carried object's lowest point over the tallest other object

}  // namespace gw::worldgen
