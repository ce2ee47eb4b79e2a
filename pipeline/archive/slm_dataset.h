// Supervisor training pairs from the archive, as JSON lines for a LoRA fine-tuning tool: every
// archived iteration (the supervisor template's input and the supervisor's answer), plus the
// paper's augmentation recipe on accepted plans, each labelled by the verifier with its errors.
#pragma once

#include "archive/archive.h"
#include "loop/supervisor.h"
#include "plan/verifier.h"

#include <functional>
#include <map>
#include <string>

namespace gw::archive {

struct DatasetOptions {
  int augment = 0;     // broken variants per accepted plan
  unsigned seed = 1;   // the same seed gives the same file
  plan::VerifierSettings verifier;
};

struct DatasetStats {
  int sessions = 0;
  int fromArchive = 0;
  int augmented = 0;
  int harmless = 0;       // variants the verifier found nothing wrong with, left out
  int notApplicable = 0;  // recipes the plan gave nothing to work on
  std::map<std::string, int> errorTypes;
  nlohmann::json toJson() const;
};

// Fills the supervisor template for one plan: the training input (system + user text).
using SupervisorInputRenderer =
    std::function<Result<models::ChatRequest>(const loop::SupervisorTurn& turn, const plan::Scene& scene)>;

// Each line: {"instruction": system prompt, "input": user prompt, "output": the answer as JSON
// text in the template's format, "error_types": ["parameter", ...] or ["none"], "source":
// "archive" | "augmented", "recipe", "session", "iteration"}.
Result<DatasetStats> exportSlmDataset(Archive& archive, const std::string& outPath,
                                      const DatasetOptions& options,
                                      const SupervisorInputRenderer& render);

// The template form of an archived supervisor answer (see SupervisorAnswer::toJson).
nlohmann::json templateAnswer(const nlohmann::json& stored);

}  // namespace gw::archive
