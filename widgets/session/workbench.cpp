#include "session/workbench.h"
#include "core/qstring.h"

#include "calibration/rebased_source.h"
#include "foxglove/foxglove_source.h"
#include "sensors/intrinsics_io.h"
#include "document/worker.h"

#include <QCoreApplication>
#include <QElapsedTimer>
#include <QThread>
#include <QTimer>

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
  relayPlanSignals();
  applyRobotTarget();
  watchWhileExecuting();
}

// The plan facet's signals come from the owners it does not hand out.
void Workbench::relayPlanSignals() {
  PlanFacet* plan = &planFacet_;
  connect(&editing_, &PlanEditing::draftAboutToChange, plan, &PlanFacet::draftAboutToChange);
  connect(&editing_, &PlanEditing::draftChanged, plan, &PlanFacet::draftChanged);
  connect(&editing_, &PlanEditing::editRefused, plan, &PlanFacet::editRefused);
  QUndoStack* stack = &editing_.undoStack();
  connect(stack, &QUndoStack::indexChanged, plan, &PlanFacet::undoChanged);
  connect(stack, &QUndoStack::cleanChanged, plan, &PlanFacet::undoChanged);
  connect(stack, &QUndoStack::canUndoChanged, plan, &PlanFacet::undoChanged);
  connect(stack, &QUndoStack::canRedoChanged, plan, &PlanFacet::undoChanged);
  connect(&execution_, &document::ExecutionController::progressed, plan, &PlanFacet::executionProgressed);
  connect(&execution_, &document::ExecutionController::runningChanged, plan, &PlanFacet::executionRunningChanged);
  connect(&execution_, &document::ExecutionController::armMoved, plan, &PlanFacet::armMoved);
  connect(&execution_, &document::ExecutionController::linkStatus, plan, &PlanFacet::linkStatus);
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
  applyWatchSettings();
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
  const bool another = !input_ || input_->paths != list || pendingSession_.has_value();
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
  if (pendingSession_.has_value()) applyPendingSession();
  emit sceneFacet_.sceneChanged(true);
  emit planFacet_.replanChanged();  // a newer frame may be what a re-plan runs on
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
