// Task text: the task parser the offline planner reads (parseTask, with the abstract-task
// rewriting before it) and the goal reader the verifier's simulation checks (plan::parseGoal),
// on a scene of the objects the tabletop sample has (mug, bowl, box, headphone, stand, hand).
// The first byte, when below 0x20, cuts the scene's object list (tasks about no scene).
#include "fuzz_support.h"
#include "task/task_parser.h"
#include "plan/goal.h"
#include "plan/scene.h"

#include <string>
#include <vector>

namespace {

gw::plan::Scene taskScene() {
  gw::plan::Scene scene;
  const char* names[] = {"mug", "bowl", "blue box", "headphone", "headphone stand", "hand", "hook", "apple"};
  double x = 0.3;
  for (const char* name : names) {
    gw::plan::SceneObject o;
    o.name = name;
    o.marker = {x, 0.1, 0.05};
    o.extent = gw::plan::Box{{x - 0.04, 0.06, 0.0}, {x + 0.04, 0.14, 0.1}};
    scene.objects.push_back(o);
    x += 0.05;
  }
  return scene;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const gw::plan::Scene full = taskScene();
  static const gw::plan::Scene empty;
  gw::fuzz::Bytes in(data, size);
  const bool none = size > 0 && data[0] < 0x20 && (in.byte(), true);
  const std::string task = in.rest();
  const gw::plan::Scene& scene = none ? empty : full;
  std::vector<std::string> names;
  std::vector<int> labels;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    names.push_back(scene.objects[i].name);
    labels.push_back(static_cast<int>(i) + 1);
  }
  const std::string expanded = gw::task::expandAbstractTask(task, names);
  (void)gw::task::parseTask(expanded, names, labels);
  const auto goal = gw::plan::parseGoal(task, scene);
  for (const auto& clause : goal.clauses) (void)gw::plan::describeClause(clause, scene, 0.03);
  return 0;
}
