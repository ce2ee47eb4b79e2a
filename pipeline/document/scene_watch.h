// The workbench's watch of the cell while a plan executes: frames of the live stream are taken at
// a reduced rate (a setting, 5 Hz by default), perceived one at a time in a worker thread and
// compared with the scene the plan was approved on (plan/scene_change.h). A change that matters to
// the steps still to run (an object a remaining step targets, grasps or carries moved by more than
// the tolerance, or a new obstacle inside the clearance of a remaining motion) stops the arm before
// its next step: the watch is the execution controller's step gate, asked before each step (the
// simulated arm and rosbridge alike). Other changes are logged once each and the run goes on.
// Qt Core only: the workbench feeds it the stream's frames, the tests feed it theirs.
#pragma once

#include "core/frame.h"
#include "core/result.h"
#include "document/input_source.h"
#include "perception/perception.h"
#include "plan/plan.h"
#include "plan/scene.h"
#include "plan/scene_change.h"

#include <QElapsedTimer>
#include <QObject>
#include <QPointer>
#include <QString>
#include <QThread>
#include <QTimer>

#include <cstdint>
#include <functional>
#include <optional>
#include <set>
#include <string>

namespace gw::document {

class ExecutionController;

struct SceneWatchSettings {
  double rateHz = 5.0;           // frames perceived per second at most while a plan executes
  double moveToleranceM = 0.02;  // an object that moved less is where it was
  double clearanceM = 0.05;      // a new thing this close to a remaining motion is in its way
};

// Empty when the settings can be used; otherwise the reason, naming the setting.
std::string sceneWatchSettingsProblem(const SceneWatchSettings& s);

// Turns one frame into a scene; runs in the worker thread, so it must own what it uses.
using ScenePerceiver = std::function<Result<plan::Scene>(const Frame& frame)>;

// Perceives a frame as the workbench perceives a live frame: `input` (its naming, masks, workspace)
// with the frame as its only frame, and `options`.
ScenePerceiver perceiverFor(const OpenedInput& input, const perception::PerceptionOptions& options);

class SceneWatch : public QObject {
  Q_OBJECT

 public:
  explicit SceneWatch(QObject* parent = nullptr);
  ~SceneWatch() override;  // waits for a perception still running

  // Refused (nothing changes) for settings sceneWatchSettingsProblem rejects.
  Status setSettings(const SceneWatchSettings& settings);
  const SceneWatchSettings& settings() const { return settings_; }
  // How frames become scenes; without one, frames offered are not perceived.
  void setPerceiver(ScenePerceiver perceive) { perceive_ = std::move(perceive); }
  bool hasPerceiver() const { return static_cast<bool>(perceive_); }

  // Becomes `controller`'s step gate and follows its runs: a run that starts is watched against
  // the scene and the plan it was sent with, a run that ends is not watched any more.
  void attach(ExecutionController& controller);

  // Starts watching a run of `plan`, approved on `approved` (attach() calls these).
  void begin(plan::Scene approved, plan::Plan plan);
  void end();
  bool watching() const { return watching_; }
  // The 0-based index of the first step not yet begun (the steps before it run or are done).
  void setFirstRemaining(int step) { firstRemaining_ = step; }

  // A frame of the stream: it replaces one not taken yet; taken at most rateHz times a second,
  // while a run is watched and no other frame is being perceived. `perceive`, when given, is how
  // this frame becomes a scene (a view opened from files, with its own masks and names).
  void offerFrame(const Frame& frame, ScenePerceiver perceive = {});

  // The step gate: the reason to stop before step `nextStep` when the newest perceived view of
  // the cell changed what matters to the steps from `nextStep` on (or could not be perceived);
  // "" when it did not, or while nothing was perceived yet. The view is compared with the cell as
  // the plan left it when the view was taken (a view from before a grasp shows the object on the
  // table, not in the gripper); of the steps it affects, those already begun are past stopping.
  std::string gate(int nextStep) const;

  int framesOffered() const { return offered_; }
  int framesPerceived() const { return perceived_; }
  bool perceiving() const { return thread_ != nullptr; }
  // The newest view's change against the approved scene, from the first remaining step on.
  const std::optional<plan::SceneChange>& lastChange() const { return lastChange_; }
  const std::optional<plan::Scene>& newestScene() const { return newest_; }

 signals:
  // A view that changes what matters: the arm stops before its next step.
  void stopNeeded(const QString& why);
  // One line per change noticed (each one once per run), and why a frame was not perceived.
  void logged(const QString& line);
  // A frame was perceived and compared.
  void framePerceived(int count);

 private:
  void takeWhenDue();
  void finishPerception(std::uint64_t run, int takenAt, Result<plan::Scene> scene);
  plan::SceneChange changeFor(int nextStep) const;
  plan::SceneChangeParams params() const;
  std::string reasonFor(const plan::SceneChange& change) const;

  SceneWatchSettings settings_;
  ScenePerceiver perceive_;
  bool watching_ = false;
  std::uint64_t run_ = 0;  // bumps with each begin() and end(): late results are dropped
  plan::Scene approved_;
  plan::Plan plan_;
  int firstRemaining_ = 0;
  std::optional<Frame> pending_;
  ScenePerceiver pendingPerceiver_;  // empty: perceive_
  QElapsedTimer sinceTaken_;
  QTimer due_;
  QPointer<QThread> thread_;
  QPointer<ExecutionController> controller_;  // whose step gate this is
  std::optional<plan::Scene> newest_;
  int newestStep_ = 0;  // the first remaining step when the newest view was taken: the cell it shows
  std::string newestError_;  // why the newest frame could not be perceived
  std::optional<plan::SceneChange> lastChange_;
  std::set<std::string> noted_;  // the log lines this run has said already
  bool stopSaid_ = false;
  int offered_ = 0, perceived_ = 0;
};

}  // namespace gw::document
