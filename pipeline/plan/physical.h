// Grasp, place and hang as physical conditions on the scene's points: a grasp holds an object
// only when some of its points lie between the finger pads; a released object stays only when
// its lowest points are within reach of a surface below them (the table, another object, a hook)
// and its centre lies over what it touches; it hangs when that surface is the top of its
// support and its centre lies below the contact. The verifier's grasp and release steps and the
// goal predicates judge with these (checks_world.cpp, simulation.cpp).
#pragma once

#include "plan/collision.h"
#include "plan/simulation.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace gw::plan {

inline constexpr double kRestReach = 0.015;  // m: lowest points this close above a surface rest on it

struct GraspContact {
  int object = kBodyNone;  // the object most of whose points lie between the pads
  int points = 0;          // how many of them
  double opening = 0;      // m between the pads once closed on it
  // For `named` (when given): its points between the pads, and how far its nearest point is from
  // the middle of the closing volume.
  int namedPoints = 0;
  double namedDistance = 0;
};

// What closes between the fingers with the tool at `tool`: objects (moved by `world`) with points
// inside the closing volume (plan/gripper.h), grown by half a voxel for the cubes around them.
GraspContact graspContact(const Scene& scene, const WorldState& world, const CollisionWorld& cw,
                          const Eigen::Isometry3d& tool, int named);

// Where `object` would rest if let go now (the other objects as `world` has them).
Rest restOf(int object, const Scene& scene, const WorldState& world, const CollisionWorld& cw);

}  // namespace gw::plan
