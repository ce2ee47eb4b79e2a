// The workbench document: the opened input and its frames, the perceived scene, the loop's
// dialogue, the plan draft and the component statuses. Long work (reading and perceiving a
// frame, the supervision loop) runs on worker threads; results come back as queued calls, so
// the GUI thread never blocks. Views get this object, not the main window.
#pragma once

#include "document/dialogue_log.h"
#include "document/execution_controller.h"
#include "document/health.h"
#include "document/input_source.h"
#include "document/live_input.h"
#include "document/scene_state.h"
#include "plan/plan_editing.h"
#include "session/workbench_settings.h"

#include <QObject>
#include <QPoint>
#include <QStringList>

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>

class QThread;

namespace gw::ui {

using document::LiveProtocol;

// Where a plan step leads back to: its marker, its target point and the dialogue entry.
struct StepTrace {
  int row = -1;
  int objectIndex = -1;                      // into SceneState::markers(); -1 when none
  std::optional<Eigen::Vector3d> target;     // the simulated effector after the step
  int iteration = -1;                        // the loop iteration it came from
  bool closedAfter = false;                  // gripper closed after the step
};

class Workbench : public QObject {
  Q_OBJECT

 public:
  explicit Workbench(WorkbenchSettings settings = defaultSettings(), QObject* parent = nullptr);
  ~Workbench() override;

  const WorkbenchSettings& settings() const { return settings_; }
  void setSettings(const WorkbenchSettings& settings);

  // Opens an input and perceives its last frame (a sequence: its first). An error when the paths
  // cannot be opened (the sensor status says why too) or perception is busy.
  // A recording's frames come from `topics` (the defaults where they are empty).
  Status open(const QStringList& paths, const TopicChoice& topics = {});
  const document::OpenedInput* input() const { return input_ ? &*input_ : nullptr; }
  int frameCount() const;
  int frameIndex() const { return frameIndex_; }
  double frameRateHz() const;
  bool showFrame(int index);  // perceives frame `index` of the opened input
  // Subscribes to camera (or point cloud) topics on a rosbridge or Foxglove server (the Foxglove
  // channels of those topics, once advertised) and perceives the newest frame whenever
  // perception is free (document/live_input.h). The stream holds (frames are dropped and
  // counted, never queued) while the loop runs, while any step is approved and while a plan
  // executes, so that the scene under a plan never changes behind the operator's back.
  Status openLive(const QString& url, const rosbridge::RosLiveSourceSettings& topics,
                  LiveProtocol protocol = LiveProtocol::Rosbridge);
  bool live() const { return live_.isOpen(); }
  const rosbridge::LiveFrameSource* liveSource() const { return live_.source(); }
  bool perceiving() const { return perceptionThread_ != nullptr; }
  std::shared_ptr<const document::SceneState> scene() const { return scene_; }

  // The operator dragged a marker (image pixels). Re-picks and marks the object corrected.
  Status moveMarker(int objectIndex, QPoint pixel);
  // The operator names object `objectIndex` and marks it fragile or not: one undo step on the
  // plan editor's stack (Ctrl+Z); the name reaches the scene, the next prompt and the archive.
  Status renameObject(int objectIndex, const QString& name, bool fragile);

  QString task() const { return task_; }
  void setTask(const QString& task) { task_ = task; }
  // Starts the loop on the current scene; refused while the loop runs or a plan executes.
  Status run(const QString& task);
  void cancel();
  bool running() const { return loopThread_ != nullptr; }
  const document::DialogueLog& dialogue() const { return dialogue_; }
  const std::optional<loop::LoopOutcome>& outcome() const { return outcome_; }

  PlanEditing& editing() { return editing_; }
  const document::PlanDraft& draft() const { return editing_.draft(); }
  // Hands the plan to the robot target (settings: the simulated arm or rosbridge) when, and only
  // when, the draft allows it, under an approval bound to this frame's scene and the operator;
  // records the sent plan and its approval in the outbox folder.
  Status send();
  QString lastSentPath() const { return lastSent_; }
  document::ExecutionController& execution() { return execution_; }
  const document::ExecutionController& execution() const { return execution_; }
  // The stop key: stops the arm, cancels the loop and voids every approval.
  void stop();

  void selectStep(int row);
  int selectedStep() const { return selectedStep_; }
  StepTrace trace(int row) const;

  document::ComponentStatus status(document::Component c) const { return statuses_[static_cast<std::size_t>(c)]; }

  // A session file: the input, frame, task, the operator's marker corrections and object names,
  // the plan draft (approvals are never stored: they hold for one sitting) and the recorded dialogue.
  Status saveSession(const QString& path) const;
  // Opens the session's input; markers, plan and dialogue follow once its frame is perceived.
  Status openSession(const QString& path);
  // A past run from the archive (settings' archive, else the default one): its input reopened
  // when the file is still there, its dialogue replayed, its final plan in the editor.
  Status openArchivedSession(std::int64_t sessionId);
  // "id  date  task  (outcome)" per archived session, newest first, for the chooser.
  Result<std::vector<std::pair<std::int64_t, QString>>> archivedSessions() const;
  QString archivePath() const;

  // Spins the event loop until no perception and no loop runs; false on timeout.
  bool waitUntilIdle(int timeoutMs);

 signals:
  void inputOpened(const QString& description);
  void busyChanged(bool busy);
  void sceneChanged(bool newFrame);  // false: only markers moved
  void loopStarted();
  void dialogueChanged(int entry);   // -1: the whole log
  void loopFinished(bool accepted);
  void statusChanged(gw::document::Component component);
  void stepSelected(int row);
  void planSent(const QString& path);
  void message(const QString& text);

 private:
  WorkbenchSettings settings_;
  std::optional<document::OpenedInput> input_;
  int frameIndex_ = -1;
  std::shared_ptr<const document::SceneState> scene_;
  QString task_;
  document::DialogueLog dialogue_;
  std::optional<loop::LoopOutcome> outcome_;
  PlanEditing editing_;
  int selectedStep_ = -1;
  QString lastSent_;
  std::array<document::ComponentStatus, document::kComponentCount> statuses_;
  document::ExecutionController execution_;
  document::LiveInput live_;
  QThread* perceptionThread_ = nullptr;
  QThread* loopThread_ = nullptr;
  std::shared_ptr<CancelFlag> cancel_;
  nlohmann::json pendingSession_;  // applied when the session's frame has been perceived

  Status refuse(const QString& why);  // emits message(why) and returns it as the error
  void setStatus(document::Component c, document::Health h, const QString& reason);
  document::PlanDraft::Verifier makeVerifier() const;
  void startPerception(int index);
  void finishPerception(int index, Result<std::shared_ptr<document::SceneState>> result);
  void onLoopEvent(const loop::LoopEvent& event);
  void finishLoop(Result<loop::LoopOutcome> result);
  void modelStatusFromSettings();
  void applyRobotTarget();
  void onLiveFrame(const Frame& frame, const QString& description);
  bool liveHolds() const;
  void onExecutionEvent(const robot::ExecutionEvent& e);
  void applyPendingSession();
  Status openSessionDocument(const nlohmann::json& doc, const std::string& origin);
};

}  // namespace gw::ui
