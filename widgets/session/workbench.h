// The workbench document: the opened input and its frames, the perceived scene, the loop's
// dialogue, the plan draft and the component statuses. Long work (reading and perceiving a
// frame, the supervision loop) runs on worker threads; results come back as queued calls, so
// the GUI thread never blocks. Panels get the facets they need (as rviz2 displays get a
// DisplayContext), never this object: each facet is an interface of one job's const reads, its
// methods and signals (so a panel's test can run the panel on a fake), and none hands out the
// owners below (the plan editing, the execution controller).
#pragma once

#include "document/dialogue_log.h"
#include "document/execution_controller.h"
#include "document/health.h"
#include "document/input_source.h"
#include "document/live_input.h"
#include "document/scene_watch.h"
#include "document/loop_job.h"
#include "document/scene_state.h"
#include "document/session_file.h"
#include "session/plan_editing.h"
#include "session/workbench_facets.h"
#include "session/workbench_settings.h"

#include <QObject>
#include <QPoint>
#include <QStringList>
#include <QTimer>

#include <array>
#include <functional>
#include <map>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>

class QThread;

namespace gw::ui {

class Workbench : public QObject {
  Q_OBJECT

 public:
  explicit Workbench(WorkbenchSettings settings = defaultSettings(), QObject* parent = nullptr);
  ~Workbench() override;

  InputFacet& input() { return inputFacet_; }
  SceneFacet& scene() { return sceneFacet_; }
  LoopFacet& loop() { return loopFacet_; }
  PlanFacet& plan() { return planFacet_; }
  StatusFacet& statuses() { return statusFacet_; }
  SettingsFacet& settings() { return settingsFacet_; }
  const InputFacet& input() const { return inputFacet_; }
  const SceneFacet& scene() const { return sceneFacet_; }
  const LoopFacet& loop() const { return loopFacet_; }
  const PlanFacet& plan() const { return planFacet_; }
  const StatusFacet& statuses() const { return statusFacet_; }
  const SettingsFacet& settings() const { return settingsFacet_; }

  // The owners, for the composition layer (app/) and tests, never for a panel: the plan editing
  // with its undo stack, and the execution controller (the simulated arm's clock included).
  PlanEditing& editing() { return editing_; }
  const PlanEditing& editing() const { return editing_; }
  document::ExecutionController& execution() { return execution_; }
  const document::ExecutionController& execution() const { return execution_; }

  // The watch of the cell while a plan executes (its log goes to the status messages).
  const document::SceneWatch& sceneWatch() const { return watch_; }
  // Hands the watch a newer view of the cell opened from files (a scene input, as
  // `execute --watch SCENE` takes one): its newest frame, perceived with its own masks and names.
  // Refused while no plan executes, or for an input that does not open.
  Status watchView(const QStringList& paths);

  // Spins the event loop until no perception and no loop runs; false on timeout.
  bool waitUntilIdle(int timeoutMs);

  // Crash recovery: once enabled, the session (input, frame, task, plan draft with its edits,
  // marker moves and names, dialogue; the approval states for the record; a run that stopped
  // after K of its steps: its plan, K and its robot target) is written to `path` after each
  // change and every 5 s; a clean end removes it (discardRecovery, the destructor). A file still
  // there at the next start is a crash's: restoreRecovery opens it as a session (never with an
  // approval in force), says which steps of the stopped run ran, and offers Re-plan from step K+1
  // again, on the restored view.
  static QString defaultRecoveryPath();
  void enableRecovery(const QString& path);
  Status restoreRecovery(const QString& path);
  Status writeRecovery();
  void discardRecovery();

 private:
  friend class WorkbenchInputFacet;
  friend class WorkbenchSceneFacet;
  friend class WorkbenchLoopFacet;
  friend class WorkbenchPlanFacet;
  friend class WorkbenchStatusFacet;
  friend class WorkbenchSettingsFacet;

  WorkbenchInputFacet inputFacet_{*this};
  WorkbenchSceneFacet sceneFacet_{*this};
  WorkbenchLoopFacet loopFacet_{*this};
  WorkbenchPlanFacet planFacet_{*this};
  WorkbenchStatusFacet statusFacet_{*this};
  WorkbenchSettingsFacet settingsFacet_{*this};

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
  document::SceneWatch watch_;  // the cell while a plan executes (workbench_watch.cpp)
  QThread* perceptionThread_ = nullptr;
  QThread* loopThread_ = nullptr;
  std::shared_ptr<models::CancelFlag> cancel_;
  std::optional<document::SessionFile> pendingSession_;  // applied when the session's frame has been perceived
  // The archive session the operator's decisions go to: the loop run's, else one begun for them.
  std::int64_t archiveSession_ = -1;
  std::shared_ptr<document::LoopJobRecord> loopRecord_;
  std::function<bool(const QString&)> confirmDiscard_;
  QString sessionFile_;
  document::ComponentStatus lastLink_;  // the robot link's last word, for a fresh start
  // Where each marker the operator moved in this frame was before its first move (base frame):
  // steps still aimed there are flagged.
  std::map<std::size_t, Eigen::Vector3d> movedFrom_;
  // A session's calibration, put on its input as it opens (new_base <- old_base, its label).
  std::optional<std::pair<Eigen::Isometry3d, std::string>> pendingCalibration_;
  QString recoveryPath_;
  QTimer recoveryTimer_;     // every 5 s while something changed
  QTimer recoveryDebounce_;  // shortly after each change
  bool recoveryDirty_ = false;

  void relayPlanSignals();
  // The facets' work (their methods forward here).
  void setSettings(const WorkbenchSettings& settings);
  Status open(const QStringList& paths, const sensors::TopicChoice& topics);
  Status openLive(const QString& url, const rosbridge::RosLiveSourceSettings& topics, LiveProtocol protocol);
  int frameCount() const;
  double frameRateHz() const;
  bool showFrame(int index);
  bool perceiving() const { return perceptionThread_ != nullptr; }
  Status moveMarker(int objectIndex, QPoint pixel);
  Status renameObject(int objectIndex, const QString& name, bool fragile);
  Status applyCameraToBase(const Eigen::Isometry3d& cameraToBase, const QString& label);
  // The undo stack's undo and redo, refused while the loop runs (a marker or a name taken back
  // would change the scene under the loop's feet).
  void undo();
  void redo();
  Status run(const QString& task);
  void cancel();
  bool running() const { return loopThread_ != nullptr; }
  const document::PlanDraft& draft() const { return editing_.draft(); }
  Status send();
  void stop();
  void selectStep(int row);
  StepTrace trace(int row) const;
  Status saveSession(const QString& path);
  bool hasUnsentEdits() const;
  bool baseIsCamera() const;
  // A new input: the draft (archived first), the dialogue and the execution start again.
  void startAfresh(const QString& why);
  // Every status from the document as it is now (after a session opens, a loop ends, an edit).
  void recomputeSupervisorStatus();
  void setSessionFile(const QString& path);
  nlohmann::json sessionDocument() const;
  void scheduleRecovery();
  Status openSession(const QString& path);
  Status openArchivedSession(std::int64_t sessionId);
  Result<std::vector<std::pair<std::int64_t, QString>>> archivedSessions() const;
  QString archivePath() const;

  Status refuse(const QString& why);  // emits message(why) and returns it as the error
  void say(const QString& text) { emit statusFacet_.message(text); }
  void setStatus(document::Component c, document::Health h, const QString& reason);
  document::ComponentStatus status(document::Component c) const { return statuses_[static_cast<std::size_t>(c)]; }
  void setBusy(bool busy) { emit statusFacet_.busyChanged(busy); }
  document::PlanDraft::Verifier makeVerifier() const;
  void startPerception(int index);
  void finishPerception(int index, Result<std::shared_ptr<document::SceneState>> result);
  void onLoopEvent(const loop::LoopEvent& event);
  void finishLoop(Result<loop::LoopOutcome> result);
  void modelStatusFromSettings();
  void applyRobotTarget();
  void watchWhileExecuting();  // workbench_watch.cpp
  void applyWatchSettings();
  perception::PerceptionOptions watchPerception() const;
  void onLiveFrame(const Frame& frame, const QString& description);
  bool liveHolds() const;
  void onExecutionEvent(const robot::ExecutionEvent& e);
  // An operator decision to the archive (when one is set), with the session: "approve", "edit",
  // "reject" (the archive's kinds; a Send is an "approve" noted "send: ...", a Stop a "reject"
  // noted "stop: ..."). A failure is said, never in the way.
  void recordDecision(const std::string& decision, const std::string& note, const nlohmann::json& before,
                      const nlohmann::json& after);
  void applyPendingSession();
  Status openSessionDocument(document::SessionFile session, const std::string& origin);

  // Re-planning after a stopped run (workbench_replan.cpp).
  struct RunRecord {  // the last Send: what ran, on which scene, how far
    nlohmann::json plan;  // the draft as sent (VLM format, numbered by position)
    std::shared_ptr<const document::SceneState> scene;
    std::size_t done = 0;  // steps done (a resumed run counts its executed prefix)
    bool ended = false, finished = false;
    QString target;  // the arm it ran on (ExecutionController::targetDescription): a resume goes there only
    bool recovered = false;  // restored from a crash's recovery file: its scene is the restored one
  };
  // The stopped run for the recovery file (null when there is none to re-plan after), and back.
  nlohmann::json stoppedRunJson() const;
  void restoreStoppedRun(const document::StoppedRun& run);
  std::optional<RunRecord> lastRun_;
  // The newest view of the cell handed to the watch (a scene input, or a held live frame).
  struct WatchedView {
    document::OpenedInput input;
    int frame = 0;
  };
  std::optional<WatchedView> watchedView_;
  struct ReplanState {
    ReplanReview review;
    std::vector<document::DraftStep> oldSteps;  // the draft before, for a rejection
    std::shared_ptr<const document::SceneState> oldScene;
    plan::VerifierSettings settings;  // with the executed prefix (approve --from-step's)
    std::optional<robot::ResumePoint> resume;  // none when nothing ran (K = 0)
  };
  // Why a resume cannot go to the current robot target ("" when it can): the executed steps ran
  // on `ranOn`, and only that arm stands where they left it.
  QString resumeTargetProblem(const QString& ranOn) const;
  std::optional<ReplanState> replan_;
  QString replanBlocker() const;
  Status replanFromStep();
  Status confirmReplan();
  Status rejectReplan();
  // True (and the refusal said) when the review forbids this edit: an executed row, or a
  // structural edit while the re-plan is under review.
  bool replanRefusesEdit(int row, bool structural);
  bool replanRefusesApproveAll();
  struct ReplanOutput;
  void finishReplan(Result<std::shared_ptr<ReplanOutput>> result);
  void recordRunEvent(const robot::ExecutionEvent& e);
};

}  // namespace gw::ui
