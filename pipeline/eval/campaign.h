// An evaluation campaign: the paper's tasks x trials x systems on generated work cells, each
// trial run through the supervision loop with the chosen backend and scored with the paper's
// metrics against the cell's exact truth; task success is a physics simulation of the final
// plan on the cell's exact shapes (physics/truth_simulation.h), not the verifier's verdict. Trials are files (DIR/trials/<id>.json), so a rerun
// into the same folder resumes, shards of one campaign can run on different machines, and a merge
// is a union of their trial files.
#pragma once

#include "core/result.h"
#include "eval/persona.h"
#include "models/backend_factory.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace gw::eval {

// The systems (rows of the paper's table) and what each changes:
//   grounded      the annotated image with markers, the supervision loop (the paper's "Ours")
//   no-2d         the plain image, no markers or coordinates (the ablation "-2D Prompt")
//   no-slm        the annotated image, one shot: findings are not fed back (the ablation "-SLM")
//   text-llm      no image, object positions as text ("Text-guided LLM")
//   text-vlm      the plain image, positions as text ("Text-guided VLM")
//   text-vlm-cot  the same with the chain-of-thought template, prompts/cot.prompt ("Text-guided VLM (COT)")
const std::vector<std::string>& knownSystems();
std::string paperRowOf(const std::string& system);  // "Ours", "Ours (-2D Prompt)", ...

struct CampaignOptions {
  std::vector<int> tasks{1, 2, 3, 4};
  int trials = 1;
  std::vector<std::string> systems{"grounded"};
  std::string backend = "offline";  // offline | persona | openai | ollama | replay
  models::BackendConfig http;               // for openai, ollama, replay
  std::optional<models::BackendConfig> supervisor;  // the supervisor model (SLM); none: the verifier alone
  // How the cells are perceived: "segmenter", the built-in tabletop segmenter on the rendered
  // frame with object names by best mask overlap with the generator's labels; "oracle", the
  // generator's exact masks.
  std::string masks = "segmenter";
  std::optional<PersonaSpec> persona;
  std::uint64_t seed = 1;  // trial t of a task uses the work cell seeded seed + t
  int shard = 1, shards = 1;
  bool kinectNoise = false;
  std::string promptsDir;
  std::string out;
  // Authored evaluation cases (eval/authored_case.h), run beside the generated cells; their
  // trials are task 0 ("authored") in the table.
  std::vector<std::string> cases;
  int jobs = 0;            // work cells prepared at once; 0: one per core
  std::string paperTable;  // the paper's table.json; empty: no "reported by the paper" rows
  std::function<void(const std::string& line)> progress;  // one line per trial, with an ETA
};

Result<nlohmann::json> runCampaign(const CampaignOptions& options);

// Whether `trial` (read from `origin`) is a trial record this version reads: the fields the
// summary uses, with their types. The error names the file and the field.
Status checkTrialRecord(const nlohmann::json& trial, const std::string& origin);

// Reads DIR/trials/*.json and writes DIR/results.json and DIR/table.md; returns results.json.
// A trial's `success` is the truth simulation's verdict; results.json's verifier.soundness says
// how often the verifier accepted a plan that fails in the true cell and refused one that works.
Result<nlohmann::json> summariseCampaign(const std::string& dir, const std::string& paperTable);

// Copies the trial files of each folder into `out` and summarises them there.
Result<nlohmann::json> mergeCampaigns(const std::vector<std::string>& dirs, const std::string& out,
                                      const std::string& paperTable);

}  // namespace gw::eval
