#include "rosbridge/rosbridge_executor.h"
#include "core/encoding.h"

#include "core/json_limits.h"

#include <QPointer>
#include <algorithm>
#include <utility>

namespace gw::rosbridge {
namespace {

using Kind = robot::ExecutionEvent::Kind;

std::string textField(const nlohmann::json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_string() ? j[key].get<std::string>()
                                                                : std::string();
}

nlohmann::json stdString(const nlohmann::json& payload) { return {{"data", dumpLenient(payload)}}; }

}  // namespace

nlohmann::json targetsMessage(const plan::Plan& plan, const std::string& frameId, int firstStep) {
  nlohmann::json poses = nlohmann::json::array();
  for (std::size_t i = static_cast<std::size_t>(std::max(0, firstStep)); i < plan.steps.size(); ++i) {
    const plan::PlanStep& step = plan.steps[i];
    if (!step.parse.ok() || step.parse.action->kind != plan::ActionKind::MoveTo ||
        !step.parse.action->position)
      continue;
    const Eigen::Vector3d& p = *step.parse.action->position;
    poses.push_back({{"position", {{"x", p.x()}, {"y", p.y()}, {"z", p.z()}}},
                     {"orientation", {{"x", 1.0}, {"y", 0.0}, {"z", 0.0}, {"w", 0.0}}}});
  }
  // No stamp: rosbridge fills it with zero, in ROS 1 (secs) and ROS 2 (sec) spelling alike.
  return {{"header", {{"frame_id", frameId}}}, {"poses", poses}};
}

nlohmann::json planMessage(const plan::Plan& plan, const std::string& approvalId, const RunStart& start) {
  const std::size_t first = static_cast<std::size_t>(std::max(0, start.firstStep));
  nlohmann::json steps = nlohmann::json::array();
  for (std::size_t i = first; i < plan.steps.size(); ++i) {
    const plan::PlanStep& s = plan.steps[i];
    nlohmann::json step = {{"step_id", s.id}, {"action", s.actionText}};
    // The resolved target with its step id: the robot never has to look up a name itself.
    if (s.parse.ok() && s.parse.action->kind == plan::ActionKind::MoveTo && s.parse.action->position) {
      const Eigen::Vector3d& p = *s.parse.action->position;
      step["target"] = {p.x(), p.y(), p.z()};
    }
    steps.push_back(std::move(step));
  }
  nlohmann::json message = {{"approval_id", approvalId},
                             {"plan_sha256", robot::planContentHash(plan)},
                             {"from_step", first + 1},
                             {"task_steps", steps}};
  if (first > 0) {  // a resumed run: what ran before, for the robot's own ledger to confirm
    plan::Plan prefix;
    nlohmann::json ran = nlohmann::json::array();
    for (std::size_t i = 0; i < first && i < plan.steps.size(); ++i) {
      prefix.steps.push_back(plan.steps[i]);
      ran.push_back({{"step_id", plan.steps[i].id}, {"action", plan.steps[i].actionText}});
    }
    message["steps_total"] = plan.steps.size();
    message["prefix_steps"] = ran;
    message["prefix_sha256"] = robot::planContentHash(prefix);
  }
  return stdString(message);
}

RosbridgeExecutor::RosbridgeExecutor(RosbridgeClient& client,
                                     const robot::ExecutionAuthority& authority,
                                     RosbridgeTopics topics, QObject* parent)
    : RosbridgeExecutor(client, authority, RosbridgeExecutorSettings{std::move(topics)}, parent) {}

RosbridgeExecutor::RosbridgeExecutor(RosbridgeClient& client,
                                     const robot::ExecutionAuthority& authority,
                                     RosbridgeExecutorSettings settings, QObject* parent)
    : QObject(parent), client_(client), authority_(authority), settings_(std::move(settings)) {
  qRegisterMetaType<gw::robot::ExecutionEvent>();
  ackTimer_.setSingleShot(true);
  connect(&ackTimer_, &QTimer::timeout, this, [this] { onAckTimeout(); });
  connect(&approvalTimer_, &QTimer::timeout, this, [this] { checkApproval(); });
  connect(&client_, &RosbridgeClient::topicMessage, this,
          [this](const QString& topic, const nlohmann::json& msg) {
            if (topic.toStdString() == settings_.topics.status) onStatus(msg);
          });
  connect(&client_, &RosbridgeClient::linkLost, this, [this] { onLinkLost(); });
  const auto& t = settings_.topics;
  client_.advertise(t.plan, "std_msgs/String");
  client_.advertise(t.targets, "geometry_msgs/PoseArray");
  client_.advertise(t.stop, "std_msgs/String");
  client_.subscribe(t.status, "std_msgs/String");
}

void RosbridgeExecutor::execute(const plan::Plan& plan, const std::string& approvalId, const RunStart& start) {
  if (executing_) {
    emitEvent(Kind::Refused, -1,
              "approval " + approvalId_ + " is still running; stop it before starting another");
    return;
  }
  if (const std::string why = authority_.refusal(plan, approvalId); !why.empty()) {
    emitEvent(Kind::Refused, -1, "nothing was sent: " + why);
    return;
  }
  if (start.firstStep < 0 || (start.firstStep > 0 && start.firstStep >= int(plan.steps.size()))) {
    emitEvent(Kind::Refused, -1,
              "nothing was sent: the run cannot start at step " + std::to_string(start.firstStep + 1) +
                  " of a plan of " + std::to_string(plan.steps.size()) + " steps");
    return;
  }
  if (!client_.isConnected()) {
    emitEvent(Kind::Refused, -1,
              "nothing was sent: not connected to " + client_.urlText().toStdString());
    return;
  }
  executing_ = true;
  plan_ = plan;
  firstStep_ = start.firstStep;
  start_ = start;
  approvalId_ = lastApprovalId_ = approvalId;
  step_ = -1;
  stepDone_ = false;
  generation_ = authority_.generation();
  approvalTimer_.start(std::max(10, settings_.approvalPollMs));
  const std::uint64_t run = run_;
  if (!plan_.steps.empty() && !gateAllows(firstStep_)) return;
  if (!guardedPublish(settings_.topics.plan, planMessage(plan_, approvalId_, start_)) || run != run_)
    return;
  if (!guardedPublish(settings_.topics.targets, targetsMessage(plan_, settings_.baseFrame, firstStep_)) ||
      run != run_)
    return;
  if (settings_.useServices) {
    guardedStart();
    return;
  }
  emitEvent(Kind::Started, -1,
            "approval " + approvalId_ + " sent to " + client_.urlText().toStdString() + fromText());
  ackTimer_.start(settings_.ackTimeoutMs);
}

// True when the gate lets step `nextStep` begin; otherwise the arm is told to stop and the run ends.
bool RosbridgeExecutor::gateAllows(int nextStep) {
  if (!gate_) return true;
  const std::string why = gate_(nextStep);
  if (why.empty()) return true;
  if (!executing_) return false;  // the gate's work ended the run meanwhile
  const std::string id = approvalId_;
  if (step_ >= 0) sendStop(id);  // before the first step nothing was sent: nothing to stop
  finish(Kind::Stopped,
         "stopped before step " + stepText(nextStep) + ": " + why +
             (step_ >= 0 ? "; a stop was sent" : "; nothing was sent"),
         nextStep);
  return false;
}

// True when the approval still holds; otherwise the arm is told to stop and the run ends.
bool RosbridgeExecutor::stillApproved(const char* when) {
  const std::string why = authority_.refusal(plan_, approvalId_);
  if (why.empty()) return true;
  const std::string id = approvalId_;
  sendStop(id);
  finish(Kind::Stopped,
         std::string("approval went stale ") + when + ": " + why + "; a stop was sent instead",
         step_);
  return false;
}

bool RosbridgeExecutor::guardedPublish(const std::string& topic, const nlohmann::json& msg) {
  if (!stillApproved(("before publishing on " + topic).c_str())) return false;
  if (!client_.publish(topic, msg)) {
    finish(Kind::LinkLost, "the connection to " + client_.urlText().toStdString() +
                               " was lost before " + topic +
                               " was sent; the arm's state is unknown");
    return false;
  }
  record("publish", topic, msg, approvalId_);
  return true;
}

bool RosbridgeExecutor::guardedStart() {
  const std::string service = settings_.topics.startService;
  if (!stillApproved(("before calling " + service).c_str())) return false;
  const nlohmann::json args = {{"approval_id", approvalId_}};
  const std::uint64_t run = run_;
  client_.callService(
      service, args,
      [self = QPointer<RosbridgeExecutor>(this), this, run, service](const ServiceReply& reply) {
        if (!self) return;                       // the client outlived this executor
        if (run != run_ || !executing_) return;  // the run ended meanwhile (stop, link lost)
        if (!reply.answered && !client_.isConnected()) {
          onLinkLost();
          return;
        }
        if (!reply.ok) {
          const std::string id = approvalId_;
          sendStop(id);
          finish(Kind::Stopped, "the robot did not start approval " + id + ": " + reply.error +
                                    "; nothing runs, a stop was sent");
          return;
        }
        emitEvent(Kind::Started, -1, "approval " + approvalId_ + " started by " + service + fromText());
        ackTimer_.start(settings_.ackTimeoutMs);
      },
      settings_.serviceTimeoutMs);
  record("call_service", service, args, approvalId_);
  return true;
}

void RosbridgeExecutor::stop() {
  std::string id = executing_ ? approvalId_ : lastApprovalId_;
  if (id.empty())
    if (const auto current = authority_.current()) id = current->id;
  sendStop(id);
  if (executing_) finish(Kind::Stopped, "stopped by the operator; a stop was sent", step_);
}

// Stops are never gated by the authority: stopping is always allowed.
void RosbridgeExecutor::sendStop(const std::string& approvalId) {
  const nlohmann::json msg = stdString({{"approval_id", approvalId}, {"command", "stop"}});
  if (client_.publish(settings_.topics.stop, msg)) {
    record("publish", settings_.topics.stop, msg, approvalId);
  } else {
    report("the stop could not be sent: not connected to " + client_.urlText().toStdString());
  }
  if (!settings_.useServices) return;
  const nlohmann::json args = {{"approval_id", approvalId}};
  const std::string service = settings_.topics.stopService;
  client_.callService(
      service, args,
      [self = QPointer<RosbridgeExecutor>(this)](const ServiceReply& reply) {
        if (self && !reply.ok) self->report("stop service: " + reply.error);
      },
      settings_.serviceTimeoutMs);
  if (client_.isConnected()) record("call_service", service, args, approvalId);
}

void RosbridgeExecutor::onStatus(const nlohmann::json& msg) {
  const std::string data = textField(msg, "data");
  const auto parsed = parseJsonBounded(data, "a status");
  const nlohmann::json status = parsed ? *parsed : nlohmann::json();
  if (!status.is_object()) {
    ++statusIgnored_;
    report("ignored a status on " + settings_.topics.status + " that is not a JSON object");
    return;
  }
  const std::string id = textField(status, "approval_id");
  if (!executing_ || id != approvalId_) {
    ++statusIgnored_;
    report("ignored a status for approval " + (id.empty() ? "(none)" : id) +
           (executing_ ? " while " + approvalId_ + " runs" : std::string(" while nothing runs")));
    return;
  }
  if (!stillApproved("while the robot ran it")) return;
  const std::string state = textField(status, "state");
  const std::string stepId = textField(status, "step_id");
  const int index = stepId.empty() ? -1 : stepIndex(stepId);
  if (!stepId.empty() && index < 0) {
    ++statusIgnored_;
    report("ignored a status for step " + stepId + ", which the plan does not have");
    return;
  }
  onRobotState(state, index, status);
}

void RosbridgeExecutor::onRobotState(const std::string& state, int index,
                                     const nlohmann::json& status) {
  const std::string message = textField(status, "message");
  const bool needsStep = state == "running" || state == "done";
  if (needsStep && index < 0) {
    ++statusIgnored_;
    report("ignored a \"" + state + "\" status without a step_id");
    return;
  }
  // The steps run in order: the next one may start (or be reported done at once); a report for
  // any other step, a repeated "done", or "finished" before the last step is done is ignored and
  // logged, never taken as progress or as the end of the run.
  const int next = step_ < 0 ? firstStep_ : (stepDone_ ? step_ + 1 : step_);
  const auto outOfOrder = [&](const std::string& what) {
    ++statusIgnored_;
    report("ignored an out-of-order status: " + what + " while " +
           (step_ < 0 ? std::string("no step has started")
                      : "step " + stepText(step_) + (stepDone_ ? " is done" : " runs")));
  };
  if (state == "running") {
    if (index == step_ && !stepDone_) return;  // a repeated report of the step under way
    if (index != next) return outOfOrder("step " + stepText(index) + " running");
    ackTimer_.stop();
    step_ = index;
    stepDone_ = false;
    emitEvent(Kind::StepStarted, index, "step " + stepText(index) + " running", 0);
  } else if (state == "done") {
    if (index != next || (index == step_ && stepDone_))
      return outOfOrder("step " + stepText(index) + " done");
    step_ = index;
    stepDone_ = true;
    emitEvent(Kind::StepDone, index, "step " + stepText(index) + " done", 1);
    if (!executing_ || (index + 1 < int(plan_.steps.size()) && !gateAllows(index + 1))) return;
    ackTimer_.start(settings_.ackTimeoutMs);
  } else if (state == "failed" && index >= 0 && index != next && index != step_) {
    outOfOrder("step " + stepText(index) + " failed");
  } else if (state == "finished" && !(stepDone_ && step_ + 1 == int(plan_.steps.size()))) {
    outOfOrder("finished");
  } else if (state == "failed") {
    finish(Kind::StepFailed,
           "step " + stepText(index < 0 ? step_ : index) + " failed on the robot" +
               (message.empty() ? "" : ": " + message),
           index < 0 ? step_ : index);
  } else if (state == "finished") {
    finish(Kind::Finished, "approval " + approvalId_ + " finished on the robot");
  } else if (state == "refused") {
    finish(Kind::Refused,
           "the robot refused approval " + approvalId_ + (message.empty() ? "" : ": " + message));
  } else {
    ++statusIgnored_;
    report("ignored a status with the unknown state \"" + truncateUtf8(state, 40) + "\"");
  }
}

void RosbridgeExecutor::onLinkLost() {
  if (!executing_) return;
  const std::string where = step_ < 0   ? "before the first step began"
                            : stepDone_ ? "after step " + stepText(step_) + " was done"
                                        : "during step " + stepText(step_);
  // Never resumed: after a reconnect the arm may be anywhere, the operator decides.
  finish(Kind::LinkLost,
         "the connection to " + client_.urlText().toStdString() + " was lost " + where +
             "; the arm's state is unknown",
         step_);
}

void RosbridgeExecutor::onAckTimeout() {
  if (!executing_) return;
  const std::string id = approvalId_;
  const std::string what =
      step_ < 0 ? (firstStep_ > 0 ? "step " + stepText(firstStep_) : std::string("the first step"))
                : (step_ + 1 < int(plan_.steps.size()) ? "step " + stepText(step_ + 1)
                                                       : std::string("the end of the plan"));
  sendStop(id);
  finish(Kind::Stopped,
         "no acknowledgement from the robot for " + what + " within " +
             std::to_string(settings_.ackTimeoutMs) + " ms; a stop was sent",
         step_);
}

void RosbridgeExecutor::checkApproval() {
  if (!executing_) return;
  const std::uint64_t g = authority_.generation();
  if (g == generation_) return;
  generation_ = g;
  stillApproved("while the robot ran it");
}

void RosbridgeExecutor::finish(Kind kind, const std::string& message, int step) {
  executing_ = false;
  ++run_;
  ackTimer_.stop();
  approvalTimer_.stop();
  emitEvent(kind, step, message);
}

void RosbridgeExecutor::emitEvent(Kind kind, int step, const std::string& message,
                                  double progress) {
  robot::ExecutionEvent e;
  e.kind = kind;
  e.step = step;
  if (step >= 0 && step < int(plan_.steps.size())) e.stepId = plan_.steps[size_t(step)].id;
  e.message = message;
  e.progress = progress;
  report(std::string(robot::executionEventName(kind)) + ": " + message);
  emit progressed(e);
}

std::string RosbridgeExecutor::fromText() const {
  return firstStep_ > 0 ? ", from step " + stepText(firstStep_) : std::string();
}

int RosbridgeExecutor::stepIndex(const std::string& stepId) const {
  for (std::size_t i = 0; i < plan_.steps.size(); ++i)
    if (plan_.steps[i].id == stepId) return int(i);
  return -1;
}

std::string RosbridgeExecutor::stepText(int index) const {
  if (index < 0 || index >= int(plan_.steps.size())) return "?";
  return plan_.steps[size_t(index)].id;
}

void RosbridgeExecutor::record(const std::string& op, const std::string& name,
                               const nlohmann::json& body, const std::string& approvalId) {
  sent_.push_back({op, name, body, approvalId});
  if (sent_.size() > kMaxLog) sent_.pop_front();
  ++sentCount_;
  report("sent " + op + " " + name + " (approval " + approvalId + ")");
}

void RosbridgeExecutor::report(const std::string& line) {
  emit statusLine(QString::fromStdString(line));
}

}  // namespace gw::rosbridge
