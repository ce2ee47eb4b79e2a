// Evaluation cases an operator authors in the workbench: a perceived scene, its task and the plan
// the operator liked, which becomes the reference. A case is written as a work-cell folder in
// the layout of the generated ones (truth.json, perceived/scene.json and annotated.png, rgb.png),
// so `groundwork eval --cases DIR` runs every case in DIR beside the generated cells.
//
// A case's truth is the perception the operator accepted, not an exact ground truth: each
// object's points are the base-frame points of its mask, its reference point is its marker, and
// the goal is the one the goal reader takes from the task (a task it cannot read is refused, as is
// a reference plan that does not reach its own goal in the simulation). truth.json says so
// ("truth": "authored").
#pragma once

#include "core/result.h"
#include "perception/perception.h"
#include "plan/plan.h"
#include "plan/scene.h"
#include "plan/verifier.h"

#include <string>
#include <vector>

namespace gw::eval {

struct AuthoredCase {
  std::string taskText;
  plan::Plan reference;
};

// Writes the case into `dir` (created; an existing case there is replaced). `scene` is the
// verifier's scene of `perception` (with the operator's marker corrections).
Status writeAuthoredCase(const std::string& dir, const AuthoredCase& c, const perception::PerceptionResult& perception,
                         const plan::Scene& scene, const plan::VerifierSettings& settings = {});

// The case folders in `dir` (its subfolders that hold a truth.json), sorted by name; `dir`
// itself when it is one case.
Result<std::vector<std::string>> findAuthoredCases(const std::string& dir);

}  // namespace gw::eval
