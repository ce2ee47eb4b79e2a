#include "session/workbench.h"
#include "core/qstring.h"

#include "archive/archive.h"
#include "calibration/rebased_source.h"
#include "core/files.h"
#include "foxglove/foxglove_source.h"
#include "sensors/intrinsics_io.h"
#include "document/loop_job.h"
#include "document/outbox.h"
#include "document/worker.h"

#include <QCoreApplication>
#include <QDateTime>
#include <QDir>
#include <QElapsedTimer>
#include <QFileInfo>
#include <QStandardPaths>
#include <QThread>
#include <QTimer>
#include <QUrl>

#include <algorithm>
#include <functional>

namespace gw::ui {

Workbench::Workbench(WorkbenchSettings settings, QObject* parent)
    : QObject(parent), settings_(std::move(settings)), live_([this] { return perceiving() || liveHolds(); }) {
  statuses_[static_cast<std::size_t>(document::Component::Sensor)] = {document::Health::Warn, tr("no input open")};
  statuses_[static_cast<std::size_t>(document::Component::Supervisor)] = {document::Health::Ok, tr("idle")};
  statuses_[static_cast<std::size_t>(document::Component::Robot)] = {document::Health::Warn, tr("no robot target yet")};
  modelStatusFromSettings();
  connect(&editing_, &PlanEditing::draftChanged, this, [this](bool) {
    execution_.draftChanged(draft());
    live_.resume();
  });
  recoveryTimer_.setInterval(5000);
  connect(&recoveryTimer_, &QTimer::timeout, this, [this] {
    if (recoveryDirty_) (void)writeRecovery();
  });
  recoveryDebounce_.setSingleShot(true);
  recoveryDebounce_.setInterval(250);
  connect(&recoveryDebounce_, &QTimer::timeout, this, [this] { (void)writeRecovery(); });
  connect(&editing_, &PlanEditing::draftChanged, this, [this](bool) {
    scheduleRecovery();
    recomputeSupervisorStatus();
  });
  connect(&sceneFacet_, &SceneFacet::sceneChanged, this, [this](bool) { scheduleRecovery(); });
  connect(&loopFacet_, &LoopFacet::loopFinished, this, [this](bool) { scheduleRecovery(); });
  editing_.setDecisionListener([this](const std::string& decision, const std::string& note,
                                      const nlohmann::json& before, const nlohmann::json& after) {
    recordDecision(decision, note, before, after);
  });
  connect(&execution_, &document::ExecutionController::runningChanged, this, [this](bool) { live_.resume(); });
  connect(&live_, &document::LiveInput::frameTaken, this,
          [this](const Frame& frame, const QString& description) { onLiveFrame(frame, description); });
  connect(&live_, &document::LiveInput::status, this, [this](document::Health h, const QString& reason) {
    setStatus(document::Component::Sensor, h, reason);
  });
  connect(&execution_, &document::ExecutionController::linkStatus, this, [this](bool ok, const QString& text) {
    lastLink_ = {ok ? document::Health::Ok : document::Health::Warn, text};
    if (!execution_.running()) setStatus(document::Component::Robot, lastLink_.health, text);
  });
  connect(&execution_, &document::ExecutionController::progressed, this,
          [this](const robot::ExecutionEvent& e) { onExecutionEvent(e); });
  applyRobotTarget();
}

void Workbench::applyRobotTarget() {
  document::RobotTarget target;
  target.kind = settings_.robotTarget == "rosbridge" ? document::RobotTarget::Kind::Rosbridge : document::RobotTarget::Kind::Simulated;
  target.url = settings_.rosbridgeUrl;
  target.topics.plan = settings_.rosPlanTopic;
  target.topics.status = settings_.rosStatusTopic;
  target.topics.stop = settings_.rosStopTopic;
  target.topics.targets = settings_.rosTargetsTopic;
  target.topics.startService = settings_.rosStartService;
  target.topics.stopService = settings_.rosStopService;
  if (auto st = execution_.setTarget(target); !st) setStatus(document::Component::Robot, document::Health::Error, qs(st.error()));
}

void Workbench::onExecutionEvent(const robot::ExecutionEvent& e) {
  using K = robot::ExecutionEvent::Kind;
  const QString text = qs(e.message);
  switch (e.kind) {
    case K::Started:
    case K::StepStarted:
    case K::StepDone: setStatus(document::Component::Robot, document::Health::Ok, text); break;
    case K::Finished: setStatus(document::Component::Robot, document::Health::Ok, tr("done: %1").arg(text)); break;
    case K::Stopped:
    case K::Refused: setStatus(document::Component::Robot, document::Health::Warn, text); break;
    case K::StepFailed:
    case K::LinkLost: setStatus(document::Component::Robot, document::Health::Error, text); break;
  }
  if (robot::isTerminal(e.kind)) say(text);
}

Workbench::~Workbench() {
  discardRecovery();  // a clean end: nothing to recover
  if (cancel_) cancel_->store(true);
  for (QThread* t : {perceptionThread_, loopThread_})
    if (t) t->wait();
}

void Workbench::modelStatusFromSettings() {
  const models::BackendConfig& vlm = settings_.vlm;
  const QString what = vlm.kind == "offline" ? tr("offline planner (rule-based, not a model)")
                                             : qs(vlm.kind + (vlm.model.empty() ? "" : " " + vlm.model));
  setStatus(document::Component::Model, document::Health::Ok, what);
}

void Workbench::setSettings(const WorkbenchSettings& settings) {
  const bool targetChanged = settings.robotTarget != settings_.robotTarget ||
                             settings.rosbridgeUrl != settings_.rosbridgeUrl ||
                             settings.rosPlanTopic != settings_.rosPlanTopic ||
                             settings.rosStatusTopic != settings_.rosStatusTopic ||
                             settings.rosStopTopic != settings_.rosStopTopic ||
                             settings.rosTargetsTopic != settings_.rosTargetsTopic ||
                             settings.rosStartService != settings_.rosStartService ||
                             settings.rosStopService != settings_.rosStopService;
  const bool weightsChanged = settings.weights != settings_.weights || settings.workspace != settings_.workspace;
  settings_ = settings;
  if (targetChanged) applyRobotTarget();
  modelStatusFromSettings();
  if (scene_) editing_.draft().setVerifier(makeVerifier());
  // New confidence weights change every marker, a new workspace the objects: the frame is
  // perceived again, here and only here.
  if (weightsChanged && scene_) showFrame(frameIndex_);
}

void Workbench::setStatus(document::Component c, document::Health h, const QString& reason) {
  statuses_[static_cast<std::size_t>(c)] = {h, reason};
  emit statusFacet_.statusChanged(c);
}

int Workbench::frameCount() const { return input_ && input_->source ? input_->source->frameCount() : 0; }

double Workbench::frameRateHz() const { return input_ && input_->source ? input_->source->frameRateHz() : 0; }

Status Workbench::open(const QStringList& paths, const sensors::TopicChoice& topics) {
  if (perceiving() || running()) {
    return refuse(perceiving() ? tr("still reading the previous input") : tr("the loop is running: cancel it first"));
  }
  live_.close();
  std::vector<std::string> list;
  for (const auto& p : paths) list.push_back(p.toStdString());
  sensors::FormatOptions options;
  options.depthScale = settings_.rgbdDepthScale;
  if (auto K = sensors::parseIntrinsics(settings_.rgbdIntrinsics)) options.K = *K;
  options.topics = topics;
  auto opened = document::openInput(list, options);
  if (!opened) {
    // A refused input changes nothing: what was open stays open, under its own status (an Error
    // over a scene that is fine would say the scene is wrong); with nothing open the sensor says why.
    if (!input_) setStatus(document::Component::Sensor, document::Health::Error, qs(opened.error()));
    QStringList formats;
    for (const auto& f : document::inputFormats().formats()) formats << QStringLiteral("  - ") + qs(f->description());
    emit inputFacet_.openRefused(tr("%1\n\n%2\n\nGroundwork opens:\n%3")
                                     .arg(qs(opened.error()),
                                          input_ ? tr("Nothing changed: %1 stays open.").arg(qs(input_->describe()))
                                                 : tr("Nothing is open."),
                                          formats.join(QLatin1Char('\n'))));
    return refuse(tr("not opened: %1").arg(qs(opened.error())));
  }
  const bool another = !input_ || input_->paths != list || !pendingSession_.is_null();
  if (another && execution_.running())
    return refuse(tr("a plan is executing: stop it (F12) or let it end before opening another input"));
  if (another && hasUnsentEdits() && confirmDiscard_ &&
      !confirmDiscard_(tr("The plan draft holds edits that were not sent. Open %1 and set the draft aside "
                          "(it is archived)?")
                           .arg(paths.join(QStringLiteral(", ")))))
    return refuse(tr("not opened: the draft and its unsent edits are kept"));
  if (another) startAfresh(tr("a new input was opened: %1").arg(paths.join(QStringLiteral(", "))));
  input_ = std::move(opened).value();
  if (pendingCalibration_) {
    input_->source = std::make_shared<calibration::RebasedSource>(input_->source, pendingCalibration_->first,
                                                                  pendingCalibration_->second);
    pendingCalibration_.reset();
  }
  if (another) {
    archiveSession_ = -1;  // decisions about this input start their own session
    scene_.reset();        // the old scene is not this input's, even while this one is perceived
    movedFrom_.clear();
  }
  if (!input_->task.empty()) task_ = qs(input_->task);
  emit inputFacet_.inputOpened(qs(input_->describe()));
  const int count = input_->source->frameCount();
  startPerception(input_->scene && input_->scene->isSequence ? 0 : count - 1);
  return {};
}

Status Workbench::openLive(const QString& url, const rosbridge::RosLiveSourceSettings& topics,
                           LiveProtocol protocol) {
  if (perceiving() || running() || execution_.running())
    return refuse(tr("busy: wait for the loop, the perception or the execution to end"));
  if (hasUnsentEdits() && confirmDiscard_ &&
      !confirmDiscard_(tr("The plan draft holds edits that were not sent. Open the stream %1 and set the draft "
                          "aside (it is archived)?").arg(url)))
    return refuse(tr("not opened: the draft and its unsent edits are kept"));
  if (auto st = live_.open(url, topics, protocol); !st) {
    setStatus(document::Component::Sensor, document::Health::Error, qs(st.error()));
    return st;
  }
  startAfresh(tr("a live stream was opened: %1").arg(url));
  scene_.reset();
  movedFrom_.clear();
  document::OpenedInput in;
  in.kind = document::kLiveKind;
  in.paths = {url.toStdString()};
  input_ = std::move(in);
  frameIndex_ = -1;
  emit inputFacet_.inputOpened(url);
  return {};
}

Status Workbench::refuse(const QString& why) {
  say(why);
  return makeError(why.toStdString());
}

bool Workbench::liveHolds() const {
  if (running() || execution_.running()) return true;
  const document::PlanDraft& d = draft();
  for (std::size_t i = 0; i < d.size(); ++i)
    if (d.state(i) == document::StepState::Approved) return true;
  return false;
}

void Workbench::onLiveFrame(const Frame& frame, const QString& description) {
  if (!input_ || input_->kind != document::kLiveKind) return;
  input_->source = std::make_shared<document::SnapshotSource>(frame, description.toStdString());
  startPerception(0);
}

bool Workbench::showFrame(int index) {
  if (!input_ || perceiving() || running() || index < 0 || index >= frameCount()) return false;
  startPerception(index);
  return true;
}

void Workbench::startPerception(int index) {
  perception::PerceptionOptions options;
  if (auto w = confidence::parseWeights(settings_.weights)) options.confidence.weights = *w;
  document::OpenedInput input = *input_;
  if (!settings_.workspace.empty())
    if (auto box = segmentation::parseWorkspace(settings_.workspace)) input.workspace = *box;
  setStatus(document::Component::Sensor, document::Health::Warn,
            tr("perceiving frame %1 of %2").arg(index + 1).arg(input.source->frameCount()));
  perceptionThread_ = document::runInWorker(
      this, [input, index, options] { return document::perceiveFrame(input, index, options); },
      [this, index](Result<std::shared_ptr<document::SceneState>> result) { finishPerception(index, std::move(result)); });
  setBusy(true);
}

void Workbench::finishPerception(int index, Result<std::shared_ptr<document::SceneState>> result) {
  if (perceptionThread_) perceptionThread_->wait();
  perceptionThread_ = nullptr;
  if (live_.isOpen()) QTimer::singleShot(0, this, [this] { live_.resume(); });
  setBusy(running());
  if (!result) {
    setStatus(document::Component::Sensor, document::Health::Error, qs(result.error()));
    say(qs(result.error()));
    if (!scene_) emit sceneFacet_.sceneChanged(true);  // a new input's first frame failed: the views show none
    return;
  }
  const bool sameFrame = scene_ && index == frameIndex_;
  scene_ = std::move(result).value();
  if (!sameFrame) movedFrom_.clear();
  frameIndex_ = index;
  const Frame& f = scene_->frame();
  int withMarker = 0;
  for (const auto& m : scene_->markers()) withMarker += m.hasMarker() ? 1 : 0;
  const document::Health h = withMarker > 0 ? document::Health::Ok : document::Health::Warn;
  QString reason = tr("%1: %2x%3, frame %4/%5, %6 object(s) with a marker")
                       .arg(qs(input_->describe()))
                       .arg(f.width())
                       .arg(f.height())
                       .arg(index + 1)
                       .arg(frameCount())
                       .arg(withMarker);
  if (scene_->markers().empty())
    reason = tr("the scene has no objects%1; %2")
                 .arg(scene_->segmentationNote().empty() ? QString() : QStringLiteral(": ") + qs(scene_->segmentationNote()),
                      reason);
  else if (!scene_->segmentationNote().empty())
    reason += QStringLiteral(" (") + qs(scene_->segmentationNote()) + QStringLiteral(")");
  if (input_->scene && input_->scene->cameraToBaseGuess && !dynamic_cast<const calibration::RebasedSource*>(input_->source.get()))
    reason += tr(" (camera_to_base: a GUESS from the scene's camera_to_base_file)");
  document::Health health = h;
  if (baseIsCamera()) {  // first, unless the scene has no objects, which matters more
    const QString uncalibrated = tr("no camera_to_base: the base frame is the camera's (Scene > Calibrate camera)");
    reason = scene_->markers().empty() ? reason + QStringLiteral("; ") + uncalibrated : uncalibrated + QStringLiteral("; ") + reason;
    health = document::Health::Warn;
  }
  setStatus(document::Component::Sensor, health, reason);
  editing_.draft().frameChanged(makeVerifier());
  if (!pendingSession_.is_null()) applyPendingSession();
  emit sceneFacet_.sceneChanged(true);
}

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
    editing_.loadPlan(it.plan, it.index);
  }
  recomputeSupervisorStatus();
  emit loopFacet_.dialogueChanged(-1);
  emit loopFacet_.loopFinished(outcome_->accepted());
}

Status Workbench::send() {
  const document::PlanDraft& d = draft();
  if (running() || !scene_ || !d.canSend()) {
    return refuse(running() ? tr("the loop is still running")
                  : !scene_ ? tr("no scene to send a plan for")
                            : tr("not sent: %1").arg(qs(d.sendBlocker())));
  }
  // The approval unit decides, as for `approve` and `execute` (document::ExecutionController::send).
  document::SendOptions options;
  options.settings = settings_.verifierSettings();
  options.task = task_.toStdString();
  options.cloudSha256 = scene_->cloudSha256();
  options.allowUnsigned = settings_.allowUnsignedApprovals;
  const nlohmann::json planJson = d.toJson();
  auto approval = execution_.send(d, scene_->planScene(), scene_->sceneJson().dump(), settings_.operatorOrLogin(), options);
  if (!approval) {
    setStatus(document::Component::Robot, document::Health::Warn, qs(approval.error()));
    return refuse(qs(approval.error()));
  }
  // The approvals went out with this send: whatever becomes of the run, they never enable Send
  // again (the run goes on: the draft's revision is unchanged).
  editing_.draft().markSent();
  editing_.undoStack().setClean();  // the edits went out: a new input need not ask about them
  recordDecision("approve", "send: approval " + approval->id + " to " + execution_.targetDescription().toStdString() +
                                (approval->signature.empty() ? " (unsigned)" : " (signed)"),
                 planJson, {{"plan", planJson}, {"approval", robot::toJson(*approval)}});
  QString folder = qs(settings_.outboxFolder);
  if (folder.isEmpty())  // beside the archive: ~/.local/share/groundwork/outbox
    folder = QFileInfo(qs(archive::defaultArchivePath())).absolutePath() + QStringLiteral("/outbox");
  nlohmann::json doc = {{"task", task_.toStdString()},
                        {"scene", input_ && !input_->paths.empty() ? input_->paths.front() : std::string()},
                        {"frame", frameIndex_},
                        {"target", execution_.targetDescription().toStdString()},
                        {"approval", robot::toJson(*approval)},
                        {"plan", planJson},
                        {"verification", plan::toJson(d.verification())},
                        {"approved_revision", d.revision()}};
  const auto written = document::Outbox(folder.toStdString()).record(doc);
  if (!written) say(tr("sent, but the record was not written: %1").arg(qs(written.error())));
  lastSent_ = written ? qs(*written) : QString();
  emit planFacet_.planSent(lastSent_);
  return {};
}

void Workbench::stop() {
  const auto inForce = execution_.authority().current();
  execution_.stop(tr("the operator pressed Stop"));
  cancel();
  const nlohmann::json planJson = draft().empty() ? nlohmann::json() : draft().toJson();
  editing_.draft().revokeApprovals();
  recordDecision("reject", std::string("stop: the operator pressed Stop") +
                               (inForce ? "; approval " + inForce->id + " revoked" : std::string("; approvals revoked")),
                 planJson, planJson);
  setStatus(document::Component::Robot, document::Health::Warn, tr("stopped by the operator: approvals revoked"));
}

void Workbench::recordDecision(const std::string& decision, const std::string& note, const nlohmann::json& before,
                               const nlohmann::json& after) {
  if (settings_.archivePath.empty()) return;  // no archive set
  auto store = archive::Archive::open(settings_.archivePath);
  if (!store) return say(tr("the decision was not archived: %1").arg(qs(store.error())));
  if (archiveSession_ < 0) {
    archive::SessionInfo info;
    info.task = task_.toStdString();
    info.sceneRef = input_ && !input_->paths.empty() ? input_->paths.front() : std::string();
    info.scene = scene_ ? scene_->sceneJson() : nlohmann::json();
    info.settings = {{"client", "groundwork gui"}, {"operator", settings_.operatorOrLogin()}};
    auto session = (*store)->beginSession(info);
    if (!session) return say(tr("the decision was not archived: %1").arg(qs(session.error())));
    archiveSession_ = *session;
  }
  archive::OperatorDecision d;
  const document::PlanDraft& plan = draft();
  for (std::size_t i = 0; i < plan.size() && !d.iteration; ++i)
    if (plan.step(i).sourceIteration >= 0) d.iteration = plan.step(i).sourceIteration;
  d.decision = decision;
  d.before = before;
  d.after = after;
  d.note = note + " (by " + settings_.operatorOrLogin() + ")";
  if (auto st = (*store)->addOperatorDecision(archiveSession_, d); !st)
    say(tr("the decision was not archived: %1").arg(qs(st.error())));
}

void Workbench::selectStep(int row) {
  if (row >= static_cast<int>(draft().size())) row = -1;
  selectedStep_ = row;
  emit planFacet_.stepSelected(row);
}

StepTrace Workbench::trace(int row) const {
  StepTrace t;
  const document::PlanDraft& d = draft();
  if (row < 0 || row >= static_cast<int>(d.size())) return t;
  t.row = row;
  const document::DraftStep& s = d.step(static_cast<std::size_t>(row));
  t.iteration = s.sourceIteration;
  const auto& reports = d.verification().steps;
  if (static_cast<std::size_t>(row) < reports.size()) {
    t.target = reports[static_cast<std::size_t>(row)].effector;
    t.closedAfter = !reports[static_cast<std::size_t>(row)].held.empty();
  }
  if (scene_) {
    const std::string object = s.parse.ok() ? s.parse.action->object : std::string();
    std::optional<Eigen::Vector3d> target = s.parse.ok() ? s.parse.action->position : std::nullopt;
    if (!target) target = t.target;
    t.objectIndex = scene_->objectForStep(object, target);
  }
  return t;
}

bool Workbench::waitUntilIdle(int timeoutMs) {
  QElapsedTimer timer;
  timer.start();
  while (perceiving() || running()) {
    if (timer.elapsed() > timeoutMs) return false;
    QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
    QThread::msleep(2);
  }
  QCoreApplication::processEvents();
  return true;
}

}  // namespace gw::ui
