// One run of the supervision loop, as the workbench and `groundwork plan` both start it: the task,
// a snapshot of the scene and the image, the settings; the backends, the template prompts and the
// archive recorder made from them, wired in this one place so that both record the same. Runs on
// any thread (the workbench's worker shares nothing with the GUI but the cancel flag) and
// reports through the listener.
#pragma once

#include "core/result.h"
#include "loop/loop.h"
#include "models/backend_factory.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace gw::document {

struct LoopJob {
  std::string task;
  plan::Scene scene;
  std::vector<models::ChatImage> images;
  std::string sceneRef;  // the opened file, for the record
  std::string imageRef;  // the image file, when one was given, for the record
  loop::LoopSettings settings;
  models::BackendConfig vlm;
  std::optional<models::BackendConfig> slm;  // none: the verifier alone supervises
  std::string promptsFolder;
  std::string archivePath;  // "" = the run is not archived
  // Whether an archive that cannot be opened stops the run (the command line, where the operator
  // asked for it) or is only a warning (the workbench, which must go on planning).
  bool archiveRequired = false;
  std::string client = "groundwork gui";  // who ran it, for the archive
};

// Where the run was archived, when it was.
struct LoopJobRecord {
  std::string archivePath;
  std::int64_t sessionId = -1;  // -1: not archived
};

// Runs the loop to its end. VlmAnswered events carry the reply's token usage too
// ("usage": {"prompt_tokens", "completion_tokens"}). An archive that cannot be opened is a
// warning, never a stop.
Result<loop::LoopOutcome> runLoopJob(const LoopJob& job, const loop::LoopListener& listener,
                                     const models::CancelFlag* cancel, LoopJobRecord* record = nullptr);

}  // namespace gw::document
