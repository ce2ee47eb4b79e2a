// The workbench's hooks for watching the cell while a plan executes (document/scene_watch.h):
// frames of the live stream that arrive while the run holds it go to the watch, which perceives
// them at its rate with the workbench's perception settings; the watch is the execution
// controller's step gate; what it notices goes to the status messages and, for a change that
// matters, to the robot's status before the arm stops.
#include "session/workbench.h"

#include "confidence/confidence.h"
#include "segmentation/segmentation.h"
#include "sensors/intrinsics_io.h"

namespace gw::ui {

void Workbench::applyWatchSettings() {
  document::SceneWatchSettings s = watch_.settings();
  s.rateHz = settings_.watchRateHz;
  s.moveToleranceM = settings_.watchToleranceM;
  if (auto st = watch_.setSettings(s); !st) say(tr("watch settings not applied: %1").arg(QString::fromStdString(st.error())));
}

Status Workbench::watchView(const QStringList& paths) {
  if (!execution_.running()) return refuse(tr("no plan is executing: there is nothing to watch"));
  std::vector<std::string> list;
  for (const auto& p : paths) list.push_back(p.toStdString());
  sensors::FormatOptions formats;
  formats.depthScale = settings_.rgbdDepthScale;
  if (auto K = sensors::parseIntrinsics(settings_.rgbdIntrinsics)) formats.K = *K;
  auto opened = document::openInput(list, formats);
  if (!opened) return refuse(tr("watch: %1").arg(QString::fromStdString(opened.error())));
  if (!opened->source || opened->source->frameCount() < 1)
    return refuse(tr("watch: %1 has no frame").arg(QString::fromStdString(opened->describe())));
  auto frame = opened->source->frame(opened->source->frameCount() - 1);
  if (!frame) return refuse(tr("watch: %1").arg(QString::fromStdString(frame.error())));
  watch_.offerFrame(*frame, document::perceiverFor(*opened, watchPerception()));
  watchedView_ = WatchedView{*opened, opened->source->frameCount() - 1};  // what a re-plan runs on
  return {};
}

perception::PerceptionOptions Workbench::watchPerception() const {
  perception::PerceptionOptions options;
  if (auto w = confidence::parseWeights(settings_.weights)) options.confidence.weights = *w;
  return options;
}

void Workbench::watchWhileExecuting() {
  applyWatchSettings();
  // Before the watch's own handler (attach, below) begins the run: it perceives live frames the
  // way the workbench does, and nothing when no live stream is open.
  connect(&execution_, &document::ExecutionController::progressed, this, [this](const robot::ExecutionEvent& e) {
    if (e.kind != robot::ExecutionEvent::Kind::Started) return;
    if (!input_ || input_->kind != document::kLiveKind) {
      watch_.setPerceiver({});
      return;
    }
    const perception::PerceptionOptions options = watchPerception();
    document::OpenedInput input = *input_;
    if (!settings_.workspace.empty())
      if (auto box = segmentation::parseWorkspace(settings_.workspace)) input.workspace = *box;
    watch_.setPerceiver(document::perceiverFor(input, options));
  });
  watch_.attach(execution_);
  connect(&live_, &document::LiveInput::frameHeld, this, [this](const Frame& frame) {
    if (!execution_.running()) return;
    watch_.offerFrame(frame);
    if (input_ && input_->kind == document::kLiveKind) {  // the newest view, for a re-plan
      document::OpenedInput view = *input_;
      view.source = std::make_shared<document::SnapshotSource>(frame, "the watched live frame");
      watchedView_ = WatchedView{std::move(view), 0};
    }
  });
  connect(&watch_, &document::SceneWatch::logged, this, [this](const QString& line) { say(line); });
  connect(&watch_, &document::SceneWatch::stopNeeded, this, [this](const QString& why) {
    setStatus(document::Component::Robot, document::Health::Warn, tr("stopping before the next step: %1").arg(why));
    say(tr("watch: %1; the arm stops before its next step").arg(why));
  });
}

}  // namespace gw::ui
