// The Workbench's re-plan after a stopped run (issue 25, section 2): the steps after the K that
// ran are planned again on the newest view of the cell (the one the watch was handed, else a newer
// frame of the input) from the state those steps left, in the background as the loop runs
// (loop/replan.h; its rounds go to the dialogue, cancel stops it). The result becomes a review
// (session/replan_review.h): the whole plan in the editor, the executed rows done and locked,
// the unchanged rows' approvals carried over, the changed and added rows waiting for the
// operator, who then confirms the whole; Send goes on from step K+1 under the approval unit with
// the executed prefix in the verifier settings (as `approve/execute --from-step K+1`): the
// simulated arm resumes where step K left it, a robot behind rosbridge is sent steps K+1.. with
// the prefix's record. Only to the arm the executed steps ran on. A rejection puts back the plan
// and the scene from before. Every decision goes to the archive.
#include "session/workbench.h"
#include "core/qstring.h"

#include "document/loop_job.h"
#include "document/prompt_image.h"
#include "document/worker.h"
#include "plan/scene_change.h"
#include "segmentation/segmentation.h"

#include <QThread>

namespace gw::ui {

struct Workbench::ReplanOutput {
  loop::ReplanResult result;
  std::shared_ptr<const document::SceneState> view;  // the newest view the re-plan ran on
  bool newView = false;                              // perceived for it (not the current scene)
  plan::SceneChange change;                          // the view against the scene the run had
};

namespace {

struct ReplanJob {
  std::string task;
  nlohmann::json oldPlan;
  plan::Scene approvedScene;
  std::size_t executed = 0;
  std::shared_ptr<const document::SceneState> view;  // null: perceive input's frame first
  document::OpenedInput input;
  int frame = 0;
  perception::PerceptionOptions perception;
  document::ImageFormat format = document::ImageFormat::Png;
  loop::LoopSettings settings;
  models::BackendConfig vlm;
  std::optional<models::BackendConfig> slm;
  std::string promptsFolder, archivePath, sceneRef;
  double moveToleranceM = 0.02;
};

std::vector<MovedObject> movedObjects(const plan::SceneChange& change, const plan::Scene& before, const plan::Scene& now) {
  std::vector<MovedObject> out;
  for (const auto& m : change.moved) {
    const int a = before.find(m.name), b = now.find(m.name);
    if (a < 0 || b < 0) continue;
    MovedObject o;
    o.name = m.name;
    o.byM = m.byM;
    o.from = before.objects[static_cast<std::size_t>(a)].marker;
    o.fromPx = before.objects[static_cast<std::size_t>(a)].markerPx;
    o.to = now.objects[static_cast<std::size_t>(b)].marker;
    o.toPx = now.objects[static_cast<std::size_t>(b)].markerPx;
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace

void Workbench::recordRunEvent(const robot::ExecutionEvent& e) {
  if (!lastRun_) return;
  using K = robot::ExecutionEvent::Kind;
  if (e.kind == K::StepDone && e.step >= 0) lastRun_->done = static_cast<std::size_t>(e.step) + 1;
  if (robot::isTerminal(e.kind)) {
    lastRun_->ended = true;
    lastRun_->finished = e.kind == K::Finished;
  }
  if (robot::isTerminal(e.kind) || e.kind == K::Started) emit planFacet_.replanChanged();
  if (e.kind == K::StepDone || robot::isTerminal(e.kind)) scheduleRecovery();  // the steps that ran
}

QString Workbench::replanBlocker() const {
  if (running()) return tr("the loop is running");
  if (perceiving()) return tr("a frame is being perceived");
  if (execution_.running()) return tr("a plan is executing: re-plan once it stopped");
  if (!lastRun_) return tr("no plan was sent: there are no executed steps to re-plan after");
  if (lastRun_->finished) return tr("the last run finished: no step is left to re-plan");
  const std::size_t steps = lastRun_->plan.value("task_steps", nlohmann::json::array()).size();
  if (lastRun_->done >= steps) return tr("every step of the last run is done");
  if (replan_ && !replan_->review.sent()) return tr("a re-plan is under review: confirm and send it, or reject it");
  if (!scene_) return tr("no scene");
  if (lastRun_->done > 0)
    if (const QString why = resumeTargetProblem(lastRun_->target); !why.isEmpty()) return why;
  if (!watchedView_ && scene_ == lastRun_->scene && !lastRun_->recovered)
    return tr("no newer view of the cell: let the watch see one, or show a newer frame");
  return {};
}

QString Workbench::resumeTargetProblem(const QString& ranOn) const {
  const QString now = execution_.targetDescription();
  if (now == ranOn) return {};
  return tr("the executed steps ran on %1 and only that arm stands where they left it; the robot target is now %2 "
            "(set it back, or send a whole plan)")
      .arg(ranOn, now);
}

bool Workbench::replanRefusesEdit(int row, bool structural) {
  if (!replan_) return false;
  QString why;
  if (!replan_->review.sent() && structural)
    why = tr("the re-plan is under review: its rows stay as planned (approve or reject steps, or reject the re-plan)");
  else if (row >= 0 && static_cast<std::size_t>(row) < replan_->review.executed())
    why = tr("step %1 ran: the executed steps are locked").arg(row + 1);
  if (why.isEmpty()) return false;
  emit planFacet_.editRefused(why);
  say(why);
  return true;
}

bool Workbench::replanRefusesApproveAll() {
  if (!replan_ || replan_->review.sent()) return false;
  const QString why = tr("the re-plan is under review: approve its changed and added steps one by one (Ctrl+K)");
  emit planFacet_.editRefused(why);
  say(why);
  return true;
}

Status Workbench::replanFromStep() {
  if (const QString why = replanBlocker(); !why.isEmpty()) return refuse(tr("not re-planned: %1").arg(why));
  auto format = document::parseImageFormat(settings_.imageFormat);
  if (!format) return refuse(qs(format.error()));
  auto job = std::make_shared<ReplanJob>();
  job->task = task_.toStdString();
  job->oldPlan = lastRun_->plan;
  job->approvedScene = lastRun_->scene->planScene();
  job->executed = lastRun_->done;
  if (watchedView_) {
    job->input = watchedView_->input;
    job->frame = watchedView_->frame;
    job->perception = watchPerception();
    if (!settings_.workspace.empty())
      if (auto box = segmentation::parseWorkspace(settings_.workspace)) job->input.workspace = *box;
    job->sceneRef = job->input.paths.empty() ? std::string() : job->input.paths.front();
  } else {
    job->view = scene_;
    job->sceneRef = input_ && !input_->paths.empty() ? input_->paths.front() : std::string();
  }
  job->format = *format;
  job->settings = settings_.loopSettings();
  job->vlm = settings_.vlm;
  if (settings_.supervisorKind != "none") {
    job->slm = settings_.slm;
    job->slm->kind = settings_.supervisorKind;
  }
  job->promptsFolder = settings_.promptsFolder;
  job->archivePath = settings_.archivePath;
  job->moveToleranceM = settings_.watchToleranceM;
  dialogue_.clear();
  outcome_.reset();
  cancel_ = std::make_shared<models::CancelFlag>(false);
  auto cancel = cancel_;
  setStatus(document::Component::Model, document::Health::Warn, tr("re-planning with %1").arg(qs(job->vlm.kind)));
  setStatus(document::Component::Supervisor, document::Health::Warn,
            tr("re-planning the steps from %1 on the newest view").arg(job->executed + 1));
  auto listener = [this](const loop::LoopEvent& ev) {
    QMetaObject::invokeMethod(this, [this, ev] { onLoopEvent(ev); }, Qt::QueuedConnection);
  };
  auto record = std::make_shared<document::LoopJobRecord>();
  loopRecord_ = record;
  loopThread_ = document::runInWorker(
      this,
      [job, cancel, listener, record]() -> Result<std::shared_ptr<ReplanOutput>> {
        auto out = std::make_shared<ReplanOutput>();
        if (job->view) {
          out->view = job->view;
        } else {
          auto perceived = document::perceiveFrame(job->input, job->frame, job->perception);
          if (!perceived) return makeError("the newest view of the cell (" + job->sceneRef + "): " + perceived.error());
          out->view = std::move(perceived).value();
          out->newView = true;
        }
        auto images = out->view->promptImages(job->format);
        if (!images) return makeError("the newest view's image for the model: " + images.error());
        loop::ReplanRequest request;
        request.task = job->task;
        request.approvedPlan = job->oldPlan;
        request.approvedScene = &job->approvedScene;
        request.scene = &out->view->planScene();
        request.executed = job->executed;
        request.settings = job->settings;
        request.sceneRef = job->sceneRef;
        request.images = *images;
        auto result = loop::replan(request, [&](const loop::ReplanSetup& setup) {
          document::LoopJob loopJob;
          loopJob.task = request.task;
          loopJob.scene = setup.scene;
          loopJob.images = request.images;
          loopJob.sceneRef = request.sceneRef;
          loopJob.settings = setup.settings;
          loopJob.vlm = job->vlm;
          loopJob.slm = job->slm;
          loopJob.promptsFolder = job->promptsFolder;
          loopJob.archivePath = job->archivePath;
          loopJob.client = "groundwork gui (re-plan)";
          return document::runLoopJob(loopJob, listener, cancel.get(), record.get());
        });
        if (!result) return Error{result.error()};
        out->result = std::move(result).value();
        if (auto old = plan::planFromJson(job->oldPlan)) {
          plan::SceneChangeParams params;
          params.moveToleranceM = job->moveToleranceM;
          out->change = plan::compareScenes(job->approvedScene, out->view->planScene(), *old, job->executed, params);
        }
        return out;
      },
      [this](Result<std::shared_ptr<ReplanOutput>> result) { finishReplan(std::move(result)); });
  emit loopFacet_.dialogueChanged(-1);
  emit loopFacet_.loopStarted();
  emit planFacet_.replanChanged();
  say(tr("re-planning the steps after step %1 on the newest view of the cell").arg(job->executed));
  setBusy(true);
  return {};
}

void Workbench::finishReplan(Result<std::shared_ptr<ReplanOutput>> result) {
  if (loopThread_) loopThread_->wait();
  loopThread_ = nullptr;
  setBusy(perceiving());
  if (loopRecord_ && loopRecord_->sessionId >= 0) archiveSession_ = loopRecord_->sessionId;
  loopRecord_.reset();
  modelStatusFromSettings();
  // A failure changes nothing: the plan, its approvals' record and the scene stay as they were.
  auto failed = [this](const QString& why) {
    const QString text = tr("re-plan failed: %1 (the plan and the scene are as they were)").arg(why);
    loop::LoopEvent warning;
    warning.type = loop::LoopEventType::Warning;
    warning.data = {{"text", text.toStdString()}};
    dialogue_.apply(warning);
    setStatus(document::Component::Supervisor, document::Health::Warn, text);
    say(text);
    emit loopFacet_.dialogueChanged(-1);
    emit loopFacet_.loopFinished(false);
    emit planFacet_.replanChanged();
  };
  if (!result) return failed(qs(result.error()));
  if (!lastRun_) return failed(tr("the run it was for is gone (a new input was opened)"));
  ReplanOutput& out = **result;
  outcome_ = out.result.outcome;
  dialogue_.applyOutcome(*outcome_);
  if (!out.result.hasPlan())
    return failed(tr("the loop gave no plan (%1: %2)").arg(qs(out.result.outcome.outcome), qs(out.result.outcome.reason)));
  auto parsed = plan::planFromJson(out.result.plan, "the re-planned plan");
  if (!parsed) return failed(qs(parsed.error()));
  const std::size_t k = out.result.state.executed;
  const plan::Scene& before = lastRun_->scene->planScene();
  auto review = ReplanReview::make(lastRun_->plan, out.result.plan, k, out.result.diff,
                                   movedObjects(out.change, before, out.view->planScene()));
  if (!review) return failed(qs(review.error()));
  ReplanState state{std::move(review).value(), draft().snapshot(), scene_, settings_.verifierSettings(), std::nullopt};
  const loop::PrefixState& prefix = out.result.state;
  if (k > 0) {  // as approve/execute --from-step K+1 (app/commands/from_step.cpp)
    if (!prefix.effector) return failed(tr("where the executed steps left the arm is unknown"));
    state.settings = loop::settingsAfterPrefix(prefix, state.settings, true);
    robot::ResumePoint resume;
    resume.firstStep = k;
    resume.effector = *prefix.effector;
    resume.toolRotation = prefix.toolRotation;
    resume.held = prefix.held;
    if (!prefix.held.empty()) resume.heldOffset = prefix.heldOffset;
    state.resume = resume;
  }
  const nlohmann::json before_ = draft().toJson();
  replan_ = std::move(state);
  if (out.newView) {
    scene_ = out.view;
    movedFrom_.clear();
  }
  const int iteration = outcome_->finalIteration >= 0
                            ? outcome_->iterations[static_cast<std::size_t>(outcome_->finalIteration)].index
                            : -1;
  editing_.draft().setVerifier(makeVerifier());
  editing_.loadPlan(*parsed, iteration);
  editing_.draft().frameChanged(makeVerifier());  // the executed prefix's verifier on the newest view
  // The executed and unchanged steps carry their approval over; the rest wait for the operator.
  std::vector<std::string> carried, waiting;
  for (std::size_t i : replan_->review.rowsCarriedOver())
    if (editing_.draft().approve(i)) carried.push_back(document::PlanDraft::stepId(i));
  for (std::size_t i : replan_->review.rowsToApprove()) waiting.push_back(document::PlanDraft::stepId(i));
  auto join = [](const std::vector<std::string>& ids) {
    std::string s;
    for (const auto& id : ids) s += (s.empty() ? "" : ", ") + id;
    return s.empty() ? std::string("none") : s;
  };
  recordDecision("approve",
                 "re-plan from step " + std::to_string(k + 1) + " (" + replan_->review.summary() +
                     "): steps " + join(carried) + " carried over (executed or unchanged); steps " + join(waiting) +
                     " wait for the operator",
                 before_, {{"plan", out.result.plan}, {"replan", replan_->review.toJson()}});
  if (out.newView) emit sceneFacet_.sceneChanged(true);
  recomputeSupervisorStatus();
  say(tr("re-planned %1: approve the changed and added steps, then confirm the re-plan")
          .arg(qs(replan_->review.summary())));
  emit loopFacet_.dialogueChanged(-1);
  emit loopFacet_.loopFinished(outcome_->accepted());
  emit planFacet_.replanChanged();
}

Status Workbench::confirmReplan() {
  if (!replan_ || replan_->review.sent()) return refuse(tr("no re-plan is under review"));
  if (running()) return refuse(tr("the loop is running"));
  const std::string why = replan_->review.confirmBlocker(draft());
  if (!why.empty()) return refuse(tr("re-plan not confirmed: %1").arg(qs(why)));
  replan_->review.confirm(draft().revision());
  const nlohmann::json plan = draft().toJson();
  recordDecision("approve",
                 "confirm re-plan: the whole plan (" + replan_->review.summary() + "), going on from step " +
                     std::to_string(replan_->review.executed() + 1),
                 plan, {{"plan", plan}, {"replan", replan_->review.toJson()}});
  say(tr("re-plan confirmed: Send goes on from step %1").arg(replan_->review.executed() + 1));
  emit planFacet_.replanChanged();
  return {};
}

Status Workbench::rejectReplan() {
  if (!replan_ || replan_->review.sent()) return refuse(tr("no re-plan is under review"));
  if (running()) return refuse(tr("the loop is running"));
  const nlohmann::json before = draft().toJson();
  ReplanState old = std::move(*replan_);
  replan_.reset();
  const bool sceneBack = old.oldScene && old.oldScene != scene_;
  if (sceneBack) {
    scene_ = old.oldScene;
    movedFrom_.clear();
  }
  editing_.draft().setVerifier(makeVerifier());
  editing_.draft().restore(std::move(old.oldSteps));  // not an undo step: the plan from before the re-plan
  recordDecision("reject",
                 "re-plan rejected (" + old.review.summary() + "): the plan from before is back, the run stays "
                 "stopped after step " + std::to_string(old.review.executed()),
                 before, draft().toJson());
  if (sceneBack) emit sceneFacet_.sceneChanged(true);
  recomputeSupervisorStatus();
  say(tr("re-plan rejected: the plan from before is back; the run stays stopped"));
  emit planFacet_.replanChanged();
  return {};
}

}  // namespace gw::ui
