// The robot side of the workbench: sends the operator's fully approved plan to the chosen arm
// (the simulated arm, or a robot behind rosbridge), follows its progress and stops it. It holds
// the ExecutionAuthority: Send grants an approval for exactly the plan in the draft, and any later
// change of the draft (an edit, a rejected step, a new frame, a moved marker) or Stop voids it, so
// the arm's side refuses every further step. Qt Core only: the GUI and the tests drive it alike.
#pragma once

#include "rosbridge/rosbridge_client.h"
#include "rosbridge/rosbridge_executor.h"
#include "document/plan_draft.h"
#include "robot/approval.h"
#include "robot/approval_unit.h"
#include "robot/arm_model.h"
#include "robot/execution.h"
#include "robot/sim_arm.h"

#include <QElapsedTimer>
#include <QObject>
#include <QTimer>

#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace gw::document {

struct RobotTarget {
  enum class Kind { Simulated, Rosbridge };
  Kind kind = Kind::Simulated;
  std::string url = "ws://127.0.0.1:9090";  // rosbridge only
  rosbridge::RosbridgeTopics topics;
  robot::SimFaults faults;       // simulated arm only
  double simulationSpeed = 1.0;  // simulated seconds per wall-clock second
};

// What a Send binds besides the draft and the scene.
struct SendOptions {
  // The verifier settings in force; none: no limits but the arm's reach (the arm model's).
  std::optional<plan::VerifierSettings> settings;
  std::string task;         // when not empty, its goal must be reached
  std::string cloudSha256;  // of the scene's obstacle cloud (SceneState::cloudSha256)
  std::string configDir;    // the operator's key and the trusted keys; "" = robot::defaultConfigDir()
  bool allowUnsigned = false;  // the workbench setting, off by default
  // A plan whose first steps ran (a re-plan's executed prefix, as `execute --from-step`): the
  // simulated arm stands where they left it (SimulatedArm::resumeAt) and runs from
  // resume->firstStep; a robot behind rosbridge stands where its own run of those steps stopped
  // and is sent steps firstStep+1.. with the prefix's record (RosbridgeExecutor's RunStart, as
  // `execute --from-step` sends them). `settings` must hold the matching prefix (approve
  // --from-step's); the caller makes sure the prefix ran on this target (the workbench refuses a
  // resume on another target than the stopped run's).
  std::optional<robot::ResumePoint> resume;
};

class ExecutionController : public QObject {
  Q_OBJECT

 public:
  explicit ExecutionController(QObject* parent = nullptr);
  ~ExecutionController() override;

  // The arm model the simulated arm uses (and the verifier's reach check); Panda by default.
  void setArmModel(std::shared_ptr<const robot::ArmModel> model);
  std::shared_ptr<const robot::ArmModel> armModel() const { return arm_; }
  // Refused while a plan runs. A rosbridge target connects at once (and keeps reconnecting).
  Status setTarget(const RobotTarget& target);
  const RobotTarget& target() const { return target_; }
  // "the simulated arm (Franka Emika Panda)" or "the robot at ws://host:port (rosbridge)".
  QString targetDescription() const;

  // Sends the draft's plan if the draft allows it (every step approved at this revision, the
  // verifier clean), through the approval unit as `approve` and `execute` do: approvePlan binds
  // it (`operatorName`, `sceneJson` (the frame's scene) and its cloud, the settings, the arm) and
  // signs it when the operator has a key; checkForExecution checks it (a signature once operators'
  // keys exist, unless allowUnsigned) and records it in the user's ledger of used approvals. What
  // runs and is sent is the bound plan: canonical action texts, named targets resolved to
  // coordinates. Returns the approval, or why nothing was sent.
  Result<robot::Approval> send(const PlanDraft& draft, const plan::Scene& scene,
                               const std::string& sceneJson, const std::string& operatorName,
                               const SendOptions& options = {});
  // The draft changed (after any edit, approval change or scene change): the approval in force
  // holds only while the draft is still the sent plan, fully approved, at the same revision.
  void draftChanged(const PlanDraft& draft);
  // Voids the approval and stops the arm now (rosbridge: a stop is published at once).
  void stop(const QString& why);

  bool running() const { return running_; }
  int currentStep() const { return currentStep_; }  // 0-based, -1 when none
  std::optional<robot::ArmState> armState() const;
  const robot::ExecutionAuthority& authority() const { return authority_; }
  // What reached the arm: steps the simulated arm started, messages the rosbridge executor sent.
  std::uint64_t simulatedStepsStarted() const { return simSteps_; }
  const rosbridge::RosbridgeExecutor* rosbridge() const { return executor_.get(); }
  const rosbridge::RosbridgeClient* client() const { return client_.get(); }
  // Runs the simulated arm `seconds` further at once (tests; the GUI uses the timer).
  void advanceSimulation(double seconds);
  // Asked before each step of every run, on the simulated arm and through rosbridge alike, with
  // the step's 0-based index: a non-empty answer stops the run before that step (a SceneWatch).
  void setStepGate(std::function<std::string(int nextStep)> gate);
  // The plan the last Send ran (the bound plan) and the scene it was approved on.
  const plan::Plan& sentPlan() const { return sentPlan_; }
  const plan::Scene& sentScene() const { return sentScene_; }

 signals:
  void progressed(const gw::robot::ExecutionEvent& e);
  void armMoved();                 // armState() changed
  void runningChanged(bool running);
  void linkStatus(bool ok, const QString& text);  // the robot link's health, one line

 private:
  std::shared_ptr<const robot::ArmModel> arm_;
  RobotTarget target_;
  robot::ExecutionAuthority authority_;
  std::uint64_t grantedRevision_ = 0;
  std::unique_ptr<robot::ApprovalLedger> ledger_;
  std::unique_ptr<robot::SimulatedArm> sim_;
  std::unique_ptr<rosbridge::RosbridgeClient> client_;
  std::unique_ptr<rosbridge::RosbridgeExecutor> executor_;
  QTimer simTimer_;
  std::function<std::string(int)> gate_;
  plan::Plan sentPlan_;
  plan::Scene sentScene_;
  QElapsedTimer simClock_;
  bool running_ = false;
  int currentStep_ = -1;
  std::uint64_t simSteps_ = 0;

  void connectRosbridge();
  void onEvent(const robot::ExecutionEvent& e);
  void tickSimulation();
  void setRunning(bool running);
};

}  // namespace gw::document
