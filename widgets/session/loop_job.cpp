#include "session/loop_job.h"

#include <memory>

namespace gw::ui {
namespace {

// Keeps the last reply's token usage, which the loop's events do not carry.
class UsageObserver : public ModelBackend {
 public:
  explicit UsageObserver(ModelBackend& inner) : inner_(inner) {}
  std::string name() const override { return inner_.name(); }
  std::string model() const override { return inner_.model(); }
  Result<ChatReply> chat(const ChatRequest& request, const CancelFlag* cancel) override {
    auto reply = inner_.chat(request, cancel);
    last_ = reply ? reply->usage : Usage{};
    return reply;
  }
  const Usage& lastUsage() const { return last_; }

 private:
  ModelBackend& inner_;
  Usage last_;
};

std::string withKnownCorrections(const loop::VlmTurn& turn) {
  std::string feedback = turn.feedback;
  if (!turn.knownCorrections.empty()) {
    feedback += feedback.empty() ? "" : "\n";
    feedback += "Corrections that fixed this task before:";
    for (const auto& c : turn.knownCorrections) feedback += "\n- " + c;
  }
  if (!turn.revertTo.is_null()) {
    feedback += feedback.empty() ? "" : "\n";
    feedback += "Start again from this earlier plan: " + turn.revertTo.dump();
  }
  return feedback;
}

}  // namespace

loop::VlmRequestBuilder vlmRequestBuilder(const PromptLibrary& library, const PromptScene& scene,
                                          const RobotConstraints& constraints) {
  return [&library, &scene, constraints](const loop::VlmTurn& turn) -> Result<ChatRequest> {
    if (!turn.input) return makeError("the loop gave no input for the prompt");
    VlmPromptInputs in;
    in.strategy = turn.strategy;
    in.task = turn.input->task;
    in.scene = scene;
    in.constraints = constraints;
    for (const auto& h : turn.history) in.history.push_back({h.iteration, h.output, h.feedback, h.confidence});
    in.feedback = withKnownCorrections(turn);
    if (turn.roi) {
      RegionOfInterest roi;
      roi.centerPx = turn.roi->requestedPx;
      roi.radiusPx = turn.roi->radiusPx;
      roi.measured = turn.roi->measured;
      roi.pointBase = turn.roi->base;
      roi.confidence = turn.roi->confidence;
      in.roi = roi;
    }
    in.images = turn.input->images;
    in.iteration = turn.iteration;
    return buildVlmRequest(library, in);
  };
}

loop::SupervisorRequestBuilder supervisorRequestBuilder(const PromptLibrary& library, const PromptScene& scene,
                                                        const RobotConstraints& constraints) {
  return [&library, &scene, constraints](const loop::SupervisorTurn& turn) -> Result<ChatRequest> {
    SupervisorPromptInputs in;
    in.task = turn.task;
    in.vlmOutput = turn.plan;
    in.vlmRaw = turn.raw;
    in.scene = scene;
    in.constraints = constraints;
    in.feedbackHistory = turn.feedbackHistory;
    in.iteration = turn.iteration;
    return buildSupervisorRequest(library, in);
  };
}

Result<loop::LoopOutcome> runLoopJob(const LoopJob& job, const loop::LoopListener& listener,
                                     const CancelFlag* cancel) {
  auto library = PromptLibrary::standard(job.promptsFolder);
  if (!library) return Error{library.error()};
  auto vlm = makeBackend(job.vlm);
  if (!vlm) return makeError("the model backend: " + vlm.error());
  UsageObserver observed(**vlm);
  std::unique_ptr<ModelBackend> slm;
  if (job.slm) {
    auto made = makeBackend(*job.slm);
    if (!made) return makeError("the supervisor backend: " + made.error());
    slm = std::move(made).value();
  }
  loop::LoopInput input;
  input.task = job.task;
  input.scene = &job.scene;
  input.sceneRef = job.sceneRef;
  input.images = job.images;
  loop::LoopCollaborators with;
  with.vlm = &observed;
  with.slm = slm.get();
  with.vlmPrompt = vlmRequestBuilder(*library, job.promptScene, job.constraints);
  with.supervisorPrompt = supervisorRequestBuilder(*library, job.promptScene, job.constraints);
  with.cancel = cancel;
  with.listener = [&](const loop::LoopEvent& event) {
    if (!listener) return;
    if (event.type != loop::LoopEventType::VlmAnswered) return listener(event);
    loop::LoopEvent withUsage = event;
    withUsage.data["usage"] = {{"prompt_tokens", observed.lastUsage().promptTokens},
                               {"completion_tokens", observed.lastUsage().completionTokens}};
    listener(withUsage);
  };
  return loop::runSupervisionLoop(input, job.settings, with);
}

}  // namespace gw::ui
