// Goal predicates read from the task text ("hang the headphones on the stand" -> headphone within
// 3 cm above the stand), evaluated on the symbolic simulation's final world state.
#pragma once

#include "plan/scene.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace gw::plan {

enum class GoalKind {
  On,    // X rests on Y: X's bottom within tolerance above Y's top, over Y's footprint
  In,    // X inside Y's footprint, its bottom between Y's bottom and top
  Hang,  // X's grasp point within tolerance above Y's top, over Y's footprint
  Held,  // X is in the closed gripper at the end
  At,    // X (or its grasp point) within tolerance of a position, released
  Near   // X released within 0.15 m of Y's footprint
};

struct GoalClause {
  GoalKind kind = GoalKind::On;
  int object = -1;   // index into Scene::objects
  int support = -1;  // On, In, Hang, Near
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // At
  std::string text;  // the clause as written
};

struct Goal {
  std::string task;
  std::vector<GoalClause> clauses;  // the last clause per object, in task order
  bool understood = false;
  std::string reason;  // why not, when not understood
};

// Patterns: put | place | set | lay | stack | move | bring | drop X on | onto | on top of | over |
// in | into | next to | to Y; hang X on Y (and put X on a hook, a hanger, or headphones on a
// stand); pick (up) | grab | grasp | lift | take | hold | remove X (from | off Y); move | place |
// put X to | at [x, y, z]; move | place X D cm | mm | m left | right | forward | back | up | down
// (of Y): X at its marker plus the offset (or at Y's, at X's height). Abstract instructions are
// read as what they stand for (gw::task::expandAbstractTask): "I want to listen to music" is the
// headphone on the hand. Clauses joined by "then", "and", ";" or ","; "it" / "them" mean the last
// object named. Object names match the scene's (plurals and articles ignored).
// Predicates: On: X's bottom within [-1 cm, tolerance] of Y's top, X's marker or the middle of
// its extent over Y's footprint grown by the tolerance. Hang: X's grasp point (the effector where X was released, e.g. the
// headphone's bridge) within [-1 cm, tolerance] of Y's top (the hook), over Y's footprint. At: X's
// marker, grasp point or bottom centre within the tolerance of the position. Held: X in the
// closed gripper at the end. Near: X released within 0.15 m of Y's footprint.
Goal parseGoal(const std::string& task, const Scene& scene);

std::string describeClause(const GoalClause& clause, const Scene& scene, double tolerance);

}  // namespace gw::plan
