// A simulated arm that runs an approved plan on the kinematic model and the symbolic world state,
// driven by the caller's clock (a QTimer in the GUI, a loop in the CLI): deterministic, Qt-free.
#pragma once

#include "core/result.h"
#include "plan/plan.h"
#include "plan/scene.h"
#include "plan/simulation.h"
#include "robot/approval.h"
#include "robot/arm_model.h"
#include "robot/execution.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gw::robot {

// Failures to inject, by step_id (empty: none).
struct SimFaults {
  std::string unreachableStep;  // its IK is forced to fail
  std::string missedGraspStep;  // a grasp that closes on nothing ("grasp missed"); others ignore it
  std::string stallStep;        // the motion stops half-way and the step fails "stalled" ...
  double stallTimeout = 2.0;    // ... after this many simulated seconds
};

// {"unreachable_step": "3", "missed_grasp_step": "2", "stall_step": "4", "stall_timeout": 2};
// step ids may be strings or whole numbers; unknown keys are an error.
Result<SimFaults> simFaultsFromJson(const nlohmann::json& j);

struct SimArmSettings {
  double jointSpeedScale = 0.5;  // share of each joint's maximum velocity a move may use
  double gripperSeconds = 0.5;   // to open or close the gripper fully
  double gripperOpen = 0.08;     // m between the fingers when open (the Franka hand)
  double graspReach = 0.05;      // m from the TCP to an object's extent for a grasp to hold it
};

struct ArmState {
  Eigen::VectorXd joints;
  Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();  // base frame
  std::vector<Eigen::Isometry3d> linkFrames;  // ArmModel::linkFrames of `joints`
  double gripperOpening = 0;                  // m between the fingers
  std::string heldObject;                     // empty when nothing is held
  std::optional<Eigen::Vector3d> heldPosition;  // the held object's marker, now
  int step = -1;              // 0-based index of the step running or last run; -1 before any
  double stepProgress = 0;    // 0..1 within that step
};

// Where a run that resumes a plan after its first steps starts (execute --from-step): the state
// those steps left, as plan/verifier.h's PrefixStart and loop/replan.h's PrefixState give it.
struct ResumePoint {
  std::size_t firstStep = 0;  // 0-based index of the first step to run
  Eigen::Vector3d effector = Eigen::Vector3d::Zero();
  Eigen::Matrix3d toolRotation = Eigen::Matrix3d::Identity();
  std::string held;                         // "" when the gripper is open and empty
  std::optional<Eigen::Vector3d> heldOffset;  // the held object's marker minus the effector
};

class SimulatedArm {
 public:
  // Starts at the model's home pose with the gripper open and the scene's objects where they are.
  SimulatedArm(std::shared_ptr<const ArmModel> model, plan::Scene scene, SimFaults faults = {},
               SimArmSettings settings = {});
  ~SimulatedArm();
  SimulatedArm(SimulatedArm&&) noexcept;
  SimulatedArm& operator=(SimulatedArm&&) noexcept;

  // Hands `plan` to the arm if `authority` lets it run under `approvalId` now; otherwise returns
  // the refusal and queues a Refused event. The next advance() returns the Started or Refused
  // event. `authority` must outlive the run: it is asked again before every step.
  Status start(const plan::Plan& plan, const std::string& approvalId,
               const ExecutionAuthority& authority);

  // Before start(): the plan's first resume.firstStep steps have run. The arm stands with the tool
  // at the effector position (the joint solution nearest its home pose), the gripper closed on the
  // held object (carried from where the scene shows it to the offset) or open; start() then runs
  // from that step. Fails, changing nothing, when the pose has no joint solution, the held object
  // is not in the scene, or the arm is running.
  Status resumeAt(const ResumePoint& resume);
  // Runs `dtSeconds` of simulated time and returns what happened, in order. Before each step the
  // authority is asked again: a stale approval stops the run (Stopped, with the reason) before
  // that step moves anything. A step that cannot be done fails (StepFailed, in words) and ends
  // the run; after the last step comes Finished.
  std::vector<ExecutionEvent> advance(double dtSeconds);

  // The motion halts where it is; the next advance() reports Stopped.
  void stop();
  // Asked before each step, after the authority, with the step's 0-based index: a non-empty answer
  // stops the run before that step moves anything, with that reason (a watch of the cell that saw
  // the scene change under the plan).
  void setStepGate(std::function<std::string(int nextStep)> gate) { gate_ = std::move(gate); }
  bool running() const { return running_; }

  ArmState state() const;
  const plan::WorldState& world() const { return world_; }
  const plan::Scene& scene() const { return scene_; }
  const ArmModel& model() const { return *model_; }

 private:
  struct Motion;

  bool beginStep(std::vector<ExecutionEvent>& out);  // false when the run ended instead
  Status planStep(const plan::Action& action, const std::string& stepId, Motion& m) const;
  Status planMove(const Eigen::Isometry3d& target, const std::optional<double>& speed,
                  Motion& m) const;
  Status planGrasp(const plan::Action& action, const std::string& stepId, Motion& m) const;
  double runMotion(double dt, std::vector<ExecutionEvent>& out);  // returns the time left over
  void applyPose(double s);
  void endStep(std::vector<ExecutionEvent>& out);
  void endRun(ExecutionEvent::Kind kind, std::string message, std::vector<ExecutionEvent>& out);
  ExecutionEvent event(ExecutionEvent::Kind kind, std::string message, double progress) const;

  std::shared_ptr<const ArmModel> model_;
  plan::Scene scene_;
  SimFaults faults_;
  SimArmSettings settings_;
  plan::WorldState world_;
  Eigen::VectorXd joints_;
  double gripper_ = 0;

  plan::Plan plan_;
  std::string approvalId_;
  const ExecutionAuthority* authority_ = nullptr;
  std::function<std::string(int)> gate_;
  bool running_ = false;
  bool stopRequested_ = false;
  int step_ = -1;
  std::size_t firstStep_ = 0;  // resumeAt's
  std::unique_ptr<Motion> motion_;  // the step in progress; null between steps
  std::vector<ExecutionEvent> pending_;
};

}  // namespace gw::robot
