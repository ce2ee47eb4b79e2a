// The Workbench's supervision loop: a run on the current scene on a worker thread, its events
// into the dialogue as they come, cancelling, and its outcome into the plan editor.
#include "session/workbench.h"
#include "core/qstring.h"

#include "document/loop_job.h"
#include "document/worker.h"

#include <QThread>

namespace gw::ui {

Status Workbench::run(const QString& task) {
  if (running()) return refuse(tr("the loop is already running"));
  if (execution_.running()) {
    // A new plan would replace the draft the arm is executing under its approval.
    return refuse(tr("a plan is executing: stop it or wait for it to end before running the loop"));
  }
  if (!scene_) {
    return refuse(tr("open a scene first"));
  }
  if (task.trimmed().isEmpty()) {
    return refuse(tr("write a task first"));
  }
  if (scene_->markers().empty()) {
    return refuse(tr("the scene has no objects%1: the model would have nothing to name. Open another frame, "
                     "give object masks, or set the workspace (Settings)")
                      .arg(scene_->segmentationNote().empty() ? QString()
                                                               : QStringLiteral(" (") + qs(scene_->segmentationNote()) + QStringLiteral(")")));
  }
  auto format = document::parseImageFormat(settings_.imageFormat);
  if (!format) return refuse(qs(format.error()));
  auto images = scene_->promptImages(*format);
  if (!images) {
    setStatus(document::Component::Sensor, document::Health::Error, qs(images.error()));
    return refuse(qs(images.error()));
  }
  task_ = task.trimmed();
  auto job = std::make_shared<document::LoopJob>();
  job->task = task_.toStdString();
  job->scene = scene_->planScene();
  job->images = *images;
  job->sceneRef = input_ && !input_->paths.empty() ? input_->paths.front() : std::string();
  job->settings = settings_.loopSettings();
  job->vlm = settings_.vlm;
  if (settings_.supervisorKind != "none") {
    job->slm = settings_.slm;
    job->slm->kind = settings_.supervisorKind;
  }
  job->promptsFolder = settings_.promptsFolder;
  job->archivePath = settings_.archivePath;
  dialogue_.clear();
  dialogue_.setImages(*images);
  outcome_.reset();
  cancel_ = std::make_shared<models::CancelFlag>(false);
  auto cancel = cancel_;
  setStatus(document::Component::Model, document::Health::Warn, tr("asking %1").arg(qs(job->vlm.kind)));
  setStatus(document::Component::Supervisor, document::Health::Warn, tr("checking each answer"));
  auto listener = [this](const loop::LoopEvent& ev) {
    QMetaObject::invokeMethod(this, [this, ev] { onLoopEvent(ev); }, Qt::QueuedConnection);
  };
  auto record = std::make_shared<document::LoopJobRecord>();
  loopRecord_ = record;
  loopThread_ = document::runInWorker(
      this, [job, cancel, listener, record] { return document::runLoopJob(*job, listener, cancel.get(), record.get()); },
      [this](Result<loop::LoopOutcome> result) { finishLoop(std::move(result)); });
  emit loopFacet_.dialogueChanged(-1);
  emit loopFacet_.loopStarted();
  setBusy(true);
  return {};
}

void Workbench::cancel() {
  if (cancel_) cancel_->store(true);
  if (running()) say(tr("cancelling after the call in flight"));
}

void Workbench::onLoopEvent(const loop::LoopEvent& event) {
  const int entry = dialogue_.apply(event);
  if (event.type == loop::LoopEventType::Warning) say(qs(event.data.value("text", std::string())));
  emit loopFacet_.dialogueChanged(entry);
}

void Workbench::finishLoop(Result<loop::LoopOutcome> result) {
  if (loopThread_) loopThread_->wait();
  loopThread_ = nullptr;
  setBusy(perceiving());
  if (loopRecord_ && loopRecord_->sessionId >= 0) archiveSession_ = loopRecord_->sessionId;
  loopRecord_.reset();
  if (!result) {
    setStatus(document::Component::Model, document::Health::Error, qs(result.error()));
    setStatus(document::Component::Supervisor, document::Health::Warn, tr("no plan to check"));
    say(qs(result.error()));
    emit loopFacet_.loopFinished(false);
    return;
  }
  outcome_ = std::move(result).value();
  dialogue_.applyOutcome(*outcome_);
  const bool modelFailed = !outcome_->iterations.empty() && !outcome_->iterations.back().error.empty() &&
                           outcome_->iterations.back().reply.raw.empty();
  modelStatusFromSettings();
  if (modelFailed) setStatus(document::Component::Model, document::Health::Error, qs(outcome_->iterations.back().error));
  if (outcome_->finalIteration >= 0) {
    const auto& it = outcome_->iterations[static_cast<std::size_t>(outcome_->finalIteration)];
    if (replan_) {  // a new plan from the loop ends any re-plan's review
      replan_.reset();
      editing_.draft().setVerifier(makeVerifier());
    }
    editing_.loadPlan(it.plan, it.index);
  }
  recomputeSupervisorStatus();
  emit loopFacet_.dialogueChanged(-1);
  emit loopFacet_.loopFinished(outcome_->accepted());
  emit planFacet_.replanChanged();
}

}  // namespace gw::ui
