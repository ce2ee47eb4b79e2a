#include "document/loop_job.h"

#include "archive/recorder.h"
#include "loop/template_prompts.h"

#include <memory>

namespace gw::document {
namespace {

// Keeps the last reply's token usage, which the loop's events do not carry.
class UsageObserver : public models::ModelBackend {
 public:
  explicit UsageObserver(models::ModelBackend& inner) : inner_(inner) {}
  std::string name() const override { return inner_.name(); }
  std::string model() const override { return inner_.model(); }
  Result<models::ChatReply> chat(const models::ChatRequest& request, const models::CancelFlag* cancel) override {
    auto reply = inner_.chat(request, cancel);
    last_ = reply ? reply->usage : models::Usage{};
    return reply;
  }
  const models::Usage& lastUsage() const { return last_; }

 private:
  models::ModelBackend& inner_;
  models::Usage last_;
};

nlohmann::json backendJson(const models::BackendConfig& c, const models::ModelBackend& b) {
  return {{"kind", c.kind}, {"base_url", c.baseUrl}, {"model", b.model()}};  // never the key
}

}  // namespace

Result<loop::LoopOutcome> runLoopJob(const LoopJob& job, const loop::LoopListener& listener,
                                     const models::CancelFlag* cancel, LoopJobRecord* record) {
  auto vlm = models::makeBackend(job.vlm);
  if (!vlm) return makeError("the model backend: " + vlm.error());
  UsageObserver observed(**vlm);
  std::unique_ptr<models::ModelBackend> slm;
  if (job.slm) {
    auto made = models::makeBackend(*job.slm);
    if (!made) return makeError("the supervisor backend: " + made.error());
    slm = std::move(made).value();
  }
  auto vlmPrompt = loop::templateVlmPrompt(job.promptsFolder, job.settings.verifier);
  if (!vlmPrompt) return Error{vlmPrompt.error()};
  auto renderer = loop::templateSupervisorRenderer(job.promptsFolder, job.settings.verifier);
  if (!renderer) return Error{renderer.error()};
  loop::LoopInput input;
  input.task = job.task;
  input.scene = &job.scene;
  input.sceneRef = job.sceneRef;
  input.images = job.images;
  input.imageRef = job.imageRef;
  std::unique_ptr<archive::Archive> store;
  std::unique_ptr<archive::ArchiveRecorder> recorder;
  std::string archiveWarning;
  if (!job.archivePath.empty()) {
    auto opened = archive::Archive::open(job.archivePath);
    if (opened) {
      store = std::move(opened).value();
      nlohmann::json extra = {{"vlm", backendJson(job.vlm, **vlm)}, {"client", job.client}};
      if (!job.imageRef.empty()) extra["image"] = job.imageRef;
      if (slm) extra["supervisor"] = backendJson(*job.slm, *slm);
      recorder = std::make_unique<archive::ArchiveRecorder>(*store, extra);
    } else if (job.archiveRequired) {
      return Error{opened.error()};
    } else {
      archiveWarning = "the archive is not recording: " + opened.error();
    }
  }
  loop::LoopCollaborators with;
  with.vlm = &observed;
  with.slm = slm.get();
  with.vlmPrompt = *vlmPrompt;
  with.supervisorPrompt = loop::boundTo(*renderer, job.scene);
  with.recorder = recorder.get();
  with.feedback = recorder.get();
  with.cancel = cancel;
  with.listener = [&](const loop::LoopEvent& event) {
    if (!listener) return;
    if (event.type != loop::LoopEventType::VlmAnswered) return listener(event);
    loop::LoopEvent withUsage = event;
    withUsage.data["usage"] = {{"prompt_tokens", observed.lastUsage().promptTokens},
                               {"completion_tokens", observed.lastUsage().completionTokens}};
    listener(withUsage);
  };
  if (!archiveWarning.empty() && listener)
    listener(loop::LoopEvent{loop::LoopEventType::Warning, 0, "", {{"text", archiveWarning}}});
  auto outcome = loop::runSupervisionLoop(input, job.settings, with);
  if (outcome && !archiveWarning.empty()) outcome->warnings.push_back(archiveWarning);
  if (record && recorder) *record = {store->path(), recorder->sessionId()};
  return outcome;
}

}  // namespace gw::document
