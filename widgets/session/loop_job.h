// One run of the supervision loop as the workbench starts it: the task, a snapshot of the scene
// and the image, the settings; the backends and prompt builders made from them. Runs on a worker
// thread (it shares nothing with the GUI but the cancel flag) and reports through the listener.
#pragma once

#include "core/result.h"
#include "loop/loop.h"
#include "models/backend_factory.h"
#include "prompts/prompt_builder.h"

#include <optional>
#include <string>
#include <vector>

namespace gw::ui {

struct LoopJob {
  std::string task;
  plan::Scene scene;
  PromptScene promptScene;
  std::vector<ChatImage> images;
  std::string sceneRef;  // the opened file, for the record
  loop::LoopSettings settings;
  RobotConstraints constraints;
  BackendConfig vlm;
  std::optional<BackendConfig> slm;  // none: the verifier alone supervises
  std::string promptsFolder;
};

// The VLM prompt of one loop round from the prompt library (the bridge from loop::VlmTurn to the
// prompt builder's inputs), and the supervisor's.
loop::VlmRequestBuilder vlmRequestBuilder(const PromptLibrary& library, const PromptScene& scene,
                                          const RobotConstraints& constraints);
loop::SupervisorRequestBuilder supervisorRequestBuilder(const PromptLibrary& library, const PromptScene& scene,
                                                        const RobotConstraints& constraints);

// Runs the loop to its end. VlmAnswered events carry the reply's token usage too
// ("usage": {"prompt_tokens", "completion_tokens"}).
Result<loop::LoopOutcome> runLoopJob(const LoopJob& job, const loop::LoopListener& listener,
                                     const CancelFlag* cancel);

}  // namespace gw::ui
