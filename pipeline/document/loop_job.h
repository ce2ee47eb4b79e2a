// One run of the supervision loop as the workbench starts it: the task, a snapshot of the scene
// and the image, the settings; the backends, the template prompts and the archive recorder made
// from them. Runs on a worker thread (it shares nothing with the GUI but the cancel flag) and
// reports through the listener.
#pragma once

#include "core/result.h"
#include "loop/loop.h"
#include "models/backend_factory.h"

#include <optional>
#include <string>
#include <vector>

namespace gw::document {

struct LoopJob {
  std::string task;
  plan::Scene scene;
  std::vector<ChatImage> images;
  std::string sceneRef;  // the opened file, for the record
  loop::LoopSettings settings;
  BackendConfig vlm;
  std::optional<BackendConfig> slm;  // none: the verifier alone supervises
  std::string promptsFolder;
  std::string archivePath;  // "" = the run is not archived
};

// Runs the loop to its end. VlmAnswered events carry the reply's token usage too
// ("usage": {"prompt_tokens", "completion_tokens"}). An archive that cannot be opened is a
// warning, never a stop.
Result<loop::LoopOutcome> runLoopJob(const LoopJob& job, const loop::LoopListener& listener,
                                     const CancelFlag* cancel);

}  // namespace gw::document
