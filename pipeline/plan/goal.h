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
// in | into | next to | to Y; hang X on Y; pick (up) | grab | grasp | lift | take | hold X; move |
// place | put X to | at [x, y, z]. Clauses joined by "then", "and", ";" or ","; "it" / "them"
// mean the last object named. Object names match the scene's (plurals and articles ignored).
Goal parseGoal(const std::string& task, const Scene& scene);

std::string describeClause(const GoalClause& clause, const Scene& scene, double tolerance);

}  // namespace gw::plan
