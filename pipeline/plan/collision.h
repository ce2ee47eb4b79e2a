// Collision geometry of a perceived scene, through FCL (the collision library under MoveIt):
// each object's surface points and the cloud's other points (clutter) as voxel boxes in one BVH
// model per body, the table as its plane; the Panda hand (plan/gripper.h) and the object it
// holds as the moving bodies. The verifier sweeps these along every motion (constraints.cpp) and
// judges grasps, placements and hangs on the same points (physical.cpp). FCL stays inside
// collision.cpp.
#pragma once

#include "plan/gripper.h"
#include "plan/scene.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace gw::plan {

// Bodies that are not objects of the scene (objects are their index in Scene::objects).
inline constexpr int kBodyTable = -1;    // the table plane: everything below it is solid
inline constexpr int kBodyClutter = -2;  // cloud points above the table that no object owns
inline constexpr int kBodyNone = -3;

enum class HandPart { Palm, LeftFinger, RightFinger, Held };
const char* handPartName(HandPart part);  // "palm", "left finger", "right finger", "held object"

struct Proximity {
  HandPart part = HandPart::Palm;
  int body = kBodyNone;
  double distance = std::numeric_limits<double>::infinity();  // m; <= 0: in contact
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // on the obstacle, base frame
  bool found() const { return body != kBodyNone; }
  bool contact() const { return found() && distance <= 0; }
};

// The hand and what it holds at one instant.
struct HandState {
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();  // gripper::toolPose
  double opening = gripper::kMaxOpening;
  int held = -1;  // object index
};

// Contacts one motion is allowed to make, as MoveIt's allowed collision matrix, per step: the
// fingers with the object being grasped or just released, the held object with the support it
// leaves or lands on. The palm is never allowed to touch anything.
struct AllowedContacts {
  int fingers = kBodyNone;
  std::vector<int> held;
  bool allows(HandPart part, int body) const;
};

class CollisionWorld {
 public:
  // The scene's objects from their points, and the cloud's points that are neither an object's
  // (in the same or a neighbouring voxel) nor the table's (closer than `tableBand` above or below
  // its plane) inside `region` as clutter; each point a cube of side `voxel`.
  static std::shared_ptr<const CollisionWorld> build(const Scene& scene, const Box& region,
                                                     double voxel, double tableBand);
  ~CollisionWorld();
  CollisionWorld(const CollisionWorld&) = delete;
  CollisionWorld& operator=(const CollisionWorld&) = delete;

  // The nearest obstacle to the hand and the held object that `allowed` does not excuse, searched
  // up to `cap` (a farther one is not found). `motions[k]` moves object k from where the scene
  // saw it to where it is now (the held object's included).
  Proximity nearest(const HandState& hand, const std::vector<Eigen::Isometry3d>& motions,
                    const AllowedContacts& allowed, double cap) const;

  bool hasObject(int object) const;  // the object has points, so it is a body
  const std::vector<Eigen::Vector3d>& clutter() const;  // the clutter's points
  double voxel() const;

 private:
  CollisionWorld();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The collision world of `scene` for these parameters: built once and kept with the scene (its
// copies share it; safe from several threads), or built anew when the scene has no cache.
std::shared_ptr<const CollisionWorld> collisionWorldFor(const Scene& scene, const Box& region,
                                                        double voxel, double tableBand);

// The name of a body for a finding: the object's name, "the table" or "scene points".
std::string bodyName(const Scene& scene, int body);

}  // namespace gw::plan
