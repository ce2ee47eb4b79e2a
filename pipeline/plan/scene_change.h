// What a newer view of the cell changes for the part of a plan still to run: the objects that moved
// (matched to the approved scene's by name, else by nearest centre), which remaining steps
// target, grasp, carry or place on one that moved, and what new lies within the clearance of a
// remaining motion (an object the approved scene did not have, a bystander that moved into the
// path, or cloud points where the approved cloud had none). Execution stops before the next step
// when a change matters (groundwork execute --watch); other changes are reported and the run
// goes on. Pure: no files, no clock.
#pragma once

#include "plan/plan.h"
#include "plan/scene.h"

#include <cstddef>
#include <string>
#include <vector>

namespace gw::plan {

struct SceneChangeParams {
  double moveToleranceM = 0.02;  // an object that moved less is where it was
  double clearanceM = 0.05;      // what lies this close to a remaining motion is in its way
  double matchRadiusM = 0.3;     // an unnamed match is the nearest object within this
  double newPointGapM = 0.03;    // a cloud point farther than this from every approved one is new
  std::size_t newPointsForObstacle = 30;  // new cloud points near a motion that make an obstacle
};

struct MovedObject {
  std::string name;  // the approved scene's name
  double byM = 0;    // how far its centre moved
  bool affects = false;  // a remaining step targets, grasps, carries or places on it
};

struct SceneChange {
  std::vector<MovedObject> moved;          // every matched object that moved past the tolerance
  std::vector<std::string> gone;           // approved objects the new scene does not have
  int newObstacles = 0;                    // new things within the clearance of a remaining motion
  std::vector<std::string> affectedSteps;  // ids of the remaining steps the changes touch, in order
  std::vector<std::string> notes;          // one line per change, for the log
  bool matters() const { return !affectedSteps.empty() || newObstacles > 0; }
};

// `firstRemaining` is the 0-based index of the first step not yet run (the steps before it are
// done: they place the effector and decide what is held).
SceneChange compareScenes(const Scene& approved, const Scene& now, const Plan& plan, std::size_t firstRemaining,
                          const SceneChangeParams& params = {});

}  // namespace gw::plan
