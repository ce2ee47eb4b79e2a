// Reads an operator's task text ("pick up the mug, then put it on the plate") into the small set
// of intents the offline planner knows. Pure text work: objects are matched by the names given.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace gw::task {

enum class IntentKind { Pick, PutOn, PlaceAt, MoveBy, Hang, Rotate, Release, MoveTo, PlaceNear };

struct Intent {
  IntentKind kind = IntentKind::Pick;
  int object = -1;         // index into the names given to parseTask; -1 when none
  int target = -1;         // the object to put / hang it on / set it next to
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // PlaceAt / MoveTo position, MoveBy offset
  double degrees = 0;      // Rotate
  std::string clause;      // the words this intent came from, for messages
};

struct ParsedTask {
  std::vector<Intent> intents;
  std::vector<std::string> problems;  // clauses that were not understood, unknown objects, ...
};

// `objectNames` are the scene's object names; matching ignores case, '_' / '-' versus spaces and
// a plural 's'. "it" refers to the object of the previous clause; "object 3" to label 3 when
// `labels` has it.
ParsedTask parseTask(const std::string& task, const std::vector<std::string>& objectNames,
                     const std::vector<int>& labels = {});

// The words of the task patterns, for the message that lists what the planner understands.
std::string supportedTaskPatterns();

// Abstract instructions rewritten as the concrete task they stand for, given the scene's object
// names: "I want to listen to music" -> "put the headphone on the hand" (when the scene has a
// headphone-like object and a hand); "hand me the X", "give me the X", "pass me the X", "bring me
// the X", "give the X to me" -> "put the X on the hand". Any other text comes back unchanged.
// Both the task reader and the goal reader (plan/goal.h) read the rewritten text.
std::string expandAbstractTask(const std::string& task, const std::vector<std::string>& objectNames);

// Whether putting `object` on `target` means hanging it: the clause says "hook" or "hang", the
// target is a hook or hanger, or a headphone-like object goes onto a stand.
bool meansHanging(const std::string& objectName, const std::string& targetName, const std::string& clause);

// Objects grasped at the top of their extent rather than at their marker: things carried by a
// handle or band on top (headphones, a stand by its hook, a bag, a basket, a bucket).
bool graspedAtTop(const std::string& objectName);

}  // namespace gw::task
