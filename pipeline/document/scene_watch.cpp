#include "document/scene_watch.h"

#include "core/numbers.h"
#include "document/execution_controller.h"
#include "document/scene_state.h"
#include "document/worker.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <utility>

namespace gw::document {
std::string sceneWatchSettingsProblem(const SceneWatchSettings& s) {
  if (!std::isfinite(s.rateHz) || s.rateHz < 0.1 || s.rateHz > 30)
    return "watch rate: " + formatGeneral(s.rateHz) + " Hz is outside 0.1 to 30 Hz";
  if (!std::isfinite(s.moveToleranceM) || s.moveToleranceM < 0.002 || s.moveToleranceM > 0.5)
    return "watch move tolerance: " + formatGeneral(s.moveToleranceM * 100) + " cm is outside 0.2 to 50 cm";
  if (!std::isfinite(s.clearanceM) || s.clearanceM < 0 || s.clearanceM > 0.5)
    return "watch clearance: " + formatGeneral(s.clearanceM * 100) + " cm is outside 0 to 50 cm";
  return {};
}

ScenePerceiver perceiverFor(const OpenedInput& input, const perception::PerceptionOptions& options) {
  return [input, options](const Frame& frame) -> Result<plan::Scene> {
    OpenedInput one = input;
    one.source = std::make_shared<SnapshotSource>(frame, input.describe() + " (watched while executing)");
    auto state = perceiveFrame(one, 0, options);
    if (!state) return makeError(state.error());
    return (*state)->planScene();
  };
}

SceneWatch::SceneWatch(QObject* parent) : QObject(parent) {
  due_.setSingleShot(true);
  connect(&due_, &QTimer::timeout, this, [this] { takeWhenDue(); });
}

SceneWatch::~SceneWatch() {
  if (controller_) controller_->setStepGate({});  // the gate must not outlive this watch
  if (thread_) thread_->wait();                   // its queued result goes with this object
}

Status SceneWatch::setSettings(const SceneWatchSettings& settings) {
  if (const std::string why = sceneWatchSettingsProblem(settings); !why.empty()) return makeError(why);
  settings_ = settings;
  return {};
}

void SceneWatch::attach(ExecutionController& controller) {
  controller_ = &controller;
  controller.setStepGate([this](int next) { return gate(next); });
  connect(&controller, &ExecutionController::progressed, this,
          [this, &controller](const robot::ExecutionEvent& e) {
            using K = robot::ExecutionEvent::Kind;
            if (e.kind == K::Started) {
              begin(controller.sentScene(), controller.sentPlan());
            } else if (e.kind == K::StepStarted) {
              setFirstRemaining(e.step + 1);  // the running step cannot be stopped before; the next can
            } else if (robot::isTerminal(e.kind)) {
              end();
            }
          });
}

void SceneWatch::begin(plan::Scene approved, plan::Plan plan) {
  ++run_;
  approved_ = std::move(approved);
  plan_ = std::move(plan);
  watching_ = true;
  firstRemaining_ = 0;
  pending_.reset();
  newest_.reset();
  newestError_.clear();
  lastChange_.reset();
  noted_.clear();
  stopSaid_ = false;
  sinceTaken_.invalidate();
  if (!perceive_)
    emit logged(tr("watch: no live stream, so the cell is not watched during this run"));
  else
    emit logged(tr("watch: the live stream is perceived at up to %1 Hz while the plan runs (objects that "
                   "moved more than %2 cm, new things within %3 cm of a remaining motion)")
                    .arg(settings_.rateHz)
                    .arg(settings_.moveToleranceM * 100)
                    .arg(settings_.clearanceM * 100));
}

void SceneWatch::end() {
  ++run_;
  watching_ = false;
  pending_.reset();
  pendingPerceiver_ = nullptr;
  due_.stop();
}

void SceneWatch::offerFrame(const Frame& frame, ScenePerceiver perceive) {
  if (!watching_ || (!perceive_ && !perceive)) return;
  ++offered_;
  pending_ = frame;
  pendingPerceiver_ = std::move(perceive);
  takeWhenDue();
}

void SceneWatch::takeWhenDue() {
  if (!watching_ || !pending_ || thread_) return;
  const qint64 periodMs = static_cast<qint64>(std::ceil(1000.0 / settings_.rateHz));
  if (sinceTaken_.isValid() && sinceTaken_.elapsed() < periodMs) {
    if (!due_.isActive()) due_.start(static_cast<int>(periodMs - sinceTaken_.elapsed()));
    return;
  }
  sinceTaken_.start();
  Frame frame = std::move(*pending_);
  pending_.reset();
  ScenePerceiver perceive = pendingPerceiver_ ? std::move(pendingPerceiver_) : perceive_;
  pendingPerceiver_ = nullptr;
  const std::uint64_t run = run_;
  const int takenAt = std::max(0, firstRemaining_);
  thread_ = runInWorker(
      this, [perceive = std::move(perceive), frame = std::move(frame)] { return perceive(frame); },
      [this, run, takenAt](Result<plan::Scene> scene) { finishPerception(run, takenAt, std::move(scene)); });
}

void SceneWatch::finishPerception(std::uint64_t run, int takenAt, Result<plan::Scene> scene) {
  if (thread_) thread_->wait();
  thread_ = nullptr;
  if (run != run_ || !watching_) return;  // the run it was taken for ended
  ++perceived_;
  if (!scene) {
    newest_.reset();
    newestError_ = scene.error();
    if (noted_.insert("error: " + newestError_).second)
      emit logged(tr("watch: a frame could not be perceived: %1").arg(QString::fromStdString(newestError_)));
  } else {
    newest_ = std::move(scene).value();
    newestStep_ = takenAt;
    newestError_.clear();
    plan::SceneChange change = plan::compareScenes(approved_, *newest_, plan_, static_cast<std::size_t>(takenAt), params());
    for (const std::string& note : change.notes)
      if (noted_.insert(note).second) emit logged(tr("watch: %1").arg(QString::fromStdString(note)));
    lastChange_ = std::move(change);
  }
  emit framePerceived(perceived_);
  if (const std::string why = gate(firstRemaining_); !why.empty() && !stopSaid_) {
    stopSaid_ = true;
    emit stopNeeded(QString::fromStdString(why));
  }
  takeWhenDue();
}

plan::SceneChangeParams SceneWatch::params() const {
  plan::SceneChangeParams p;
  p.moveToleranceM = settings_.moveToleranceM;
  p.clearanceM = settings_.clearanceM;
  return p;
}

std::string SceneWatch::reasonFor(const plan::SceneChange& change) const {
  std::string why = "the watch saw the scene change under the plan (";
  std::string moved;
  for (const auto& m : change.moved)
    if (m.affects) moved += (moved.empty() ? "" : ", ") + m.name + " moved " + formatFixed(m.byM * 100, 1) + " cm";
  why += moved;
  if (!change.affectedSteps.empty()) {
    why += (moved.empty() ? "" : "; ") + std::string("step");
    why += change.affectedSteps.size() > 1 ? "s " : " ";
    for (std::size_t k = 0; k < change.affectedSteps.size(); ++k) why += (k ? ", " : "") + change.affectedSteps[k];
    why += " affected";
  }
  if (change.newObstacles > 0)
    why += (moved.empty() && change.affectedSteps.empty() ? "" : "; ") + std::to_string(change.newObstacles) +
           " new obstacle(s) in the way";
  return why + ")";
}

plan::SceneChange SceneWatch::changeFor(int nextStep) const {
  const int from = std::max(0, std::min(newestStep_, nextStep));
  plan::SceneChange change = plan::compareScenes(approved_, *newest_, plan_, static_cast<std::size_t>(from), params());
  std::vector<std::string> stillToRun;
  for (const std::string& id : change.affectedSteps)
    for (int i = nextStep; i < static_cast<int>(plan_.steps.size()); ++i)
      if (plan_.steps[static_cast<std::size_t>(i)].id == id) {
        stillToRun.push_back(id);
        break;
      }
  change.affectedSteps = std::move(stillToRun);
  return change;
}

std::string SceneWatch::gate(int nextStep) const {
  if (!watching_) return {};
  if (!newestError_.empty()) return "the newest view of the cell could not be perceived: " + newestError_;
  if (!newest_ || nextStep < 0 || nextStep >= static_cast<int>(plan_.steps.size())) return {};
  const plan::SceneChange change = changeFor(nextStep);
  return change.matters() ? reasonFor(change) : std::string();
}

}  // namespace gw::document
