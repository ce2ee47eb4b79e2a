// Runs an approved plan on a robot behind rosbridge: publishes the plan and its move_to targets,
// starts it, follows the robot's status per step, and stops it on demand, on a stale approval or
// on a missing acknowledgement. Every send is checked with the ExecutionAuthority first.
#pragma once

#include <QObject>
#include <QString>
#include <QTimer>
#include <cstdint>
#include <deque>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rosbridge/rosbridge_client.h"
#include "plan/plan.h"
#include "robot/approval.h"
#include "robot/execution.h"

namespace gw::rosbridge {

// Where the robot side listens. Plan and stop are std_msgs/String holding JSON text, status is
// std_msgs/String JSON from the robot, targets is a geometry_msgs/PoseArray.
struct RosbridgeTopics {
  std::string plan = "/groundwork/plan";
  std::string targets = "/groundwork/targets";
  std::string status = "/groundwork/status";
  std::string stop = "/groundwork/stop";
  std::string startService = "/groundwork/start";
  std::string stopService = "/groundwork/stop_execution";
};

struct RosbridgeExecutorSettings {
  RosbridgeTopics topics;
  // Call the start and stop services. Without them the robot starts when the plan arrives.
  bool useServices = true;
  // After the start, and after each step is done: no status within this is a silent robot.
  int ackTimeoutMs = 5000;
  int serviceTimeoutMs = 5000;
  int approvalPollMs = 100;  // how often a running plan's approval is checked again
  std::string baseFrame = "base";
};

// One message the executor handed to the client, for tests and the GUI's log.
struct SentMessage {
  std::string op;    // "publish" or "call_service"
  std::string name;  // the topic or the service
  nlohmann::json body;
  std::string approvalId;
};

// Where a run starts: the whole plan (firstStep 0), or, for `execute --from-step N`, step N
// (firstStep N-1) of a plan whose first N-1 steps have run and whose approval was given with the
// same --from-step (the caller has checked the plan file's record of those steps).
struct RunStart {
  int firstStep = 0;  // 0-based index of the first step the robot is sent
};

// The PoseArray of a plan's move_to targets that have a position (targets named by object only
// are left out), from step firstStep on, tool z pointing down: orientation (x, y, z, w) = (1, 0, 0, 0).
nlohmann::json targetsMessage(const plan::Plan& plan, const std::string& frameId, int firstStep = 0);
// {"approval_id", "plan_sha256", "from_step", "task_steps": [{"step_id", "action", "target"?}]} as
// a std_msgs/String; "target" is [x, y, z] of a move_to with coordinates. `groundwork execute`
// sends the bound plan (robot/bound_plan.h): canonical texts, named targets already resolved.
// "plan_sha256" is always the whole approved plan's robot::planContentHash (SHA-256 of the compact
// JSON [[step_id, action], ...] of every step); "from_step" is the 1-based number of the first
// step in "task_steps" (1 for a whole run). A resumed run (start.firstStep K > 0) sends only steps
// K+1.. with their own ids, plus "steps_total" (the whole plan's step count), "prefix_steps"
// ([{"step_id", "action"}] of steps 1..K, which ran before and are not to run) and
// "prefix_sha256" (planContentHash of those K steps): the robot recomputes both hashes and checks
// the prefix against its own ledger (SECURITY.md).
nlohmann::json planMessage(const plan::Plan& plan, const std::string& approvalId, const RunStart& start = {});

class RosbridgeExecutor : public QObject {
  Q_OBJECT

 public:
  RosbridgeExecutor(RosbridgeClient& client, const robot::ExecutionAuthority& authority,
                    RosbridgeExecutorSettings settings = {}, QObject* parent = nullptr);
  RosbridgeExecutor(RosbridgeClient& client, const robot::ExecutionAuthority& authority,
                    RosbridgeTopics topics, QObject* parent = nullptr);

  // Refused (and nothing sent) unless authority.refusal(plan, approvalId) is empty, the client is
  // connected, nothing else runs and start.firstStep is a step of the plan. `plan` is always the
  // whole approved plan; with start.firstStep K > 0 only steps K+1.. are sent and followed (the
  // robot reports them by the plan's own ids), the gate is first asked before step K+1 (index K).
  // Progress comes as progressed() signals, with the plan's 0-based step indexes.
  void execute(const plan::Plan& plan, const std::string& approvalId, const RunStart& start = {});
  // Publishes a stop (and calls the stop service) now, whether or not a plan runs.
  void stop();
  // Asked, after the authority, with a step's 0-based index before that step may begin: step 0
  // before anything is sent, step K+1 the moment the robot reports step K done. A non-empty answer
  // (a watch of the cell that saw the scene change under the plan) publishes a stop at once and
  // ends the run Stopped before that step, with that reason. The robot runs the plan it was sent
  // on its own: the stop reaches it between steps, as fast as the link carries it.
  void setStepGate(std::function<std::string(int nextStep)> gate) { gate_ = std::move(gate); }

  bool isExecuting() const { return executing_; }
  std::string runningApprovalId() const { return executing_ ? approvalId_ : std::string(); }
  int currentStep() const { return step_; }  // -1 before the run's first step was acknowledged
  int firstStep() const { return firstStep_; }  // the running (or last) run's RunStart::firstStep
  const std::deque<SentMessage>& sent() const { return sent_; }  // the newest kMaxLog
  std::uint64_t sentCount() const { return sentCount_; }
  int statusIgnored() const { return statusIgnored_; }
  const RosbridgeExecutorSettings& settings() const { return settings_; }

  static constexpr std::size_t kMaxLog = 1000;

 signals:
  void progressed(const gw::robot::ExecutionEvent& e);
  void statusLine(const QString& line);

 private:
  // The fuzz harness (fuzz/fuzz_ros_status.cpp) feeds frames and sets up a run without a server.
  friend struct FuzzAccess;
  bool guardedPublish(const std::string& topic, const nlohmann::json& msg);
  bool guardedStart();
  bool stillApproved(const char* when);
  bool gateAllows(int nextStep);
  void sendStop(const std::string& approvalId);
  void onStatus(const nlohmann::json& msg);
  void onRobotState(const std::string& state, int index, const nlohmann::json& status);
  void onLinkLost();
  void onAckTimeout();
  void checkApproval();
  void finish(robot::ExecutionEvent::Kind kind, const std::string& message, int step = -1);
  void emitEvent(robot::ExecutionEvent::Kind kind, int step, const std::string& message,
                 double progress = 0);
  int stepIndex(const std::string& stepId) const;
  std::string stepText(int index) const;
  std::string fromText() const;  // ", from step ID" for a resumed run
  void record(const std::string& op, const std::string& name, const nlohmann::json& body,
              const std::string& approvalId);
  void report(const std::string& line);

  RosbridgeClient& client_;
  const robot::ExecutionAuthority& authority_;
  RosbridgeExecutorSettings settings_;
  QTimer ackTimer_, approvalTimer_;
  std::function<std::string(int)> gate_;

  bool executing_ = false;
  plan::Plan plan_;
  std::string approvalId_, lastApprovalId_;
  int step_ = -1;
  int firstStep_ = 0;
  RunStart start_;
  bool stepDone_ = false;  // step_ was reported done (the next one has not begun)
  std::uint64_t run_ = 0;  // bumps when a run ends, so late service replies are recognised
  std::uint64_t generation_ = 0;

  std::deque<SentMessage> sent_;
  std::uint64_t sentCount_ = 0;
  int statusIgnored_ = 0;
};

}  // namespace gw::rosbridge

Q_DECLARE_METATYPE(gw::robot::ExecutionEvent)
