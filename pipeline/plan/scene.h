// The scene, read from the scene.json that `groundwork perceive` writes: objects with their
// markers, candidates, extents and fragility, the table plane and the cloud. The one model of a
// perceived scene: the verifier checks plans against it and the prompts stage states it to the
// models (their markers, the objects without one, the table height).
#pragma once

#include "core/result.h"
#include "plan/obstacles.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gw::plan {

struct Box {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();

  bool contains(const Eigen::Vector3d& p, double margin = 0) const;
  double distanceTo(const Eigen::Vector3d& p) const;  // 0 inside
  Box grown(double margin) const;
  Box shifted(const Eigen::Vector3d& d) const { return {min + d, max + d}; }
};

struct ScenePoint {
  Eigen::Vector2d px = Eigen::Vector2d::Zero();
  Eigen::Vector3d base = Eigen::Vector3d::Zero();
  double confidence = 0;
};

struct SceneObject {
  std::string name;
  int label = 0;
  bool fragile = false;
  Eigen::Vector3d marker = Eigen::Vector3d::Zero();  // p*_k in the robot base frame
  Eigen::Vector2d markerPx = Eigen::Vector2d::Zero();
  double confidence = 0;
  std::optional<Box> extent;
  std::vector<ScenePoint> candidates;
  // Its surface points in the base frame, what the collision checks and the grasp, place and hang
  // conditions judge: the scene's object_points file (perceive writes objects_base.pcd, the
  // mask's points voxel-sampled per object) or, without one, the cloud's points inside the
  // extent above the table. Empty when the scene has neither.
  std::vector<Eigen::Vector3d> points;
};

// An object perceive named but could not place: no valid 3D point in its mask (marker_base is
// null). The prompts name it; no motion can be grounded on it, so the verifier never sees it.
struct UnmarkedObject {
  std::string name;
  int label = 0;
};

// The scene's collision geometry, built on first use and shared by the copies of a scene
// (plan/collision.h, collisionWorldFor); opaque here.
struct CollisionCache;
std::shared_ptr<CollisionCache> makeCollisionCache();

struct Scene {
  std::string path;    // the scene.json it came from, empty when built in memory
  std::string source;  // the sensor data perceive read
  int width = 0, height = 0;
  std::vector<SceneObject> objects;
  std::vector<UnmarkedObject> unmarked;
  std::optional<Eigen::Vector4d> tablePlane;  // a x + b y + c z + d = 0, unit normal up
  std::string cloudPath;                      // resolved; empty when the scene has none
  std::shared_ptr<const ObstacleCloud> cloud;
  std::string objectPointsPath;  // resolved object_points file; empty when the scene has none
  std::shared_ptr<CollisionCache> collisionCache;  // set by the loader; null: built per use
  nlohmann::json raw;
  std::vector<std::string> notes;  // objects skipped and why

  int find(const std::string& name) const;  // -1 when no object has (about) that name
  // Signed height of `p` above the table plane; nullopt without a plane.
  std::optional<double> heightAboveTable(const Eigen::Vector3d& p) const;
};

constexpr std::size_t kMaxSceneObjects = 256;

// `anchor` resolves a relative cloud path (the scene file's own path). `loadCloud` false skips
// reading the cloud, for callers that only need the objects.
Result<Scene> sceneFromJson(const nlohmann::json& j, const std::string& anchor,
                            bool loadCloud = true);
Result<Scene> loadScene(const std::string& path, bool loadCloud = true);

// "headphones", "The Headphone", "headphone_1" all name the object "headphone".
std::string normalizedObjectName(const std::string& name);

}  // namespace gw::plan
