#include "robot/sim_arm.h"

#include "plan/format.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace gw::robot {

namespace {

constexpr double kMarkerRadius = 0.03;     // an object without an extent, seen as a small ball
constexpr double kSmoothstepPeak = 1.5;    // peak over mean speed of 3s^2 - 2s^3
constexpr int kPathSamples = 32;           // to bound the TCP speed along a joint-space move

double smoothstep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3 - 2 * s);
}

double distanceToObject(const plan::ObjectState& o, const Eigen::Vector3d& p) {
  if (o.extent) return o.extent->distanceTo(p);
  return std::max(0.0, (o.position - p).norm() - kMarkerRadius);
}

std::string percent(double share) {
  return std::to_string(static_cast<int>(std::lround(100 * std::clamp(share, 0.0, 1.0)))) + "%";
}

}  // namespace

// The step in progress: a smoothstep from one joint pose and gripper opening to another, and
// what the world learns when it ends.
struct SimulatedArm::Motion {
  Eigen::VectorXd from, to;
  double gripperFrom = 0, gripperTo = 0;
  double duration = 0;  // s
  double elapsed = 0;
  bool stalls = false;
  double stalledFor = 0;
  std::optional<Eigen::Matrix3d> toolRotation;  // a rotate step's new tool orientation
  int graspObject = -2;                         // a grasp's object, -1 nothing, -2 no grasp
  bool release = false;
  std::string failure;  // a grasp that closed on nothing fails with this
};

Result<SimFaults> simFaultsFromJson(const nlohmann::json& j) {
  SimFaults f;
  if (j.is_null()) return f;
  if (!j.is_object()) return makeError("simulated faults: expected a JSON object");
  for (const auto& [key, value] : j.items()) {
    std::string* field = key == "unreachable_step"    ? &f.unreachableStep
                         : key == "missed_grasp_step" ? &f.missedGraspStep
                         : key == "stall_step"        ? &f.stallStep
                                                      : nullptr;
    if (field) {
      if (value.is_string() && value.get<std::string>().size() <= 200)
        *field = value.get<std::string>();
      else if (value.is_number_integer())
        *field = std::to_string(value.get<long long>());
      else
        return makeError("simulated faults: \"" + key + "\" must be a step id (text or a whole "
                         "number)");
    } else if (key == "stall_timeout") {
      if (!value.is_number() || !(value.get<double>() >= 0 && value.get<double>() <= 3600))
        return makeError("simulated faults: \"stall_timeout\" must be seconds in [0, 3600]");
      f.stallTimeout = value.get<double>();
    } else {
      return makeError("simulated faults: unknown key '" + key + "' (known: unreachable_step, "
                       "missed_grasp_step, stall_step, stall_timeout)");
    }
  }
  return f;
}

SimulatedArm::SimulatedArm(std::shared_ptr<const ArmModel> model, plan::Scene scene,
                           SimFaults faults, SimArmSettings settings)
    : model_(std::move(model)),
      scene_(std::move(scene)),
      faults_(std::move(faults)),
      settings_(settings) {
  assert(model_);
  if (!(settings_.jointSpeedScale > 0 && settings_.jointSpeedScale <= 1))
    settings_.jointSpeedScale = SimArmSettings{}.jointSpeedScale;
  if (!(settings_.gripperOpen > 0)) settings_.gripperOpen = SimArmSettings{}.gripperOpen;
  if (!(settings_.gripperSeconds >= 0)) settings_.gripperSeconds = SimArmSettings{}.gripperSeconds;
  joints_ = model_->home();
  gripper_ = settings_.gripperOpen;
  world_ = plan::WorldState::initial(scene_, model_->forward(joints_).translation());
}

SimulatedArm::~SimulatedArm() = default;
SimulatedArm::SimulatedArm(SimulatedArm&&) noexcept = default;
SimulatedArm& SimulatedArm::operator=(SimulatedArm&&) noexcept = default;

Status SimulatedArm::start(const plan::Plan& plan, const std::string& approvalId,
                           const ExecutionAuthority& authority) {
  std::string why = running_ ? "the arm is already running a plan; stop it first"
                             : authority.refusal(plan, approvalId);
  if (!why.empty()) {
    ExecutionEvent e;
    e.kind = ExecutionEvent::Kind::Refused;
    e.message = "nothing was sent: " + why;
    pending_.push_back(e);
    return makeError(why);
  }
  plan_ = plan;
  approvalId_ = approvalId;
  authority_ = &authority;
  running_ = true;
  stopRequested_ = false;
  step_ = static_cast<int>(firstStep_) - 1;
  motion_.reset();
  ExecutionEvent e;
  e.kind = ExecutionEvent::Kind::Started;
  e.message = std::to_string(plan.steps.size()) + " steps under approval " + approvalId +
              " on the simulated " + model_->name() +
              (firstStep_ > 0 ? ", from step " + std::to_string(firstStep_ + 1) : std::string());
  pending_.push_back(e);
  return {};
}

Status SimulatedArm::resumeAt(const ResumePoint& r) {
  if (running_) return makeError("the arm is already running a plan");
  auto q = model_->inverse(toolPose(r.effector, r.toolRotation), model_->home());
  if (!q) return makeError("the arm cannot stand where the executed steps left it: " + q.error());
  int held = -1;
  if (!r.held.empty()) {
    held = scene_.find(r.held);
    if (held < 0) return makeError("the executed steps leave the " + r.held + " held, which the scene does not have");
  }
  joints_ = *q;
  world_ = plan::WorldState::initial(scene_, r.effector);
  world_.toolRotation = r.toolRotation;
  gripper_ = settings_.gripperOpen;
  if (held >= 0) {
    plan::ObjectState& o = world_.objects[static_cast<std::size_t>(held)];
    if (r.heldOffset) {
      const Eigen::Vector3d shift = r.effector + *r.heldOffset - o.position;
      o.position += shift;
      if (o.extent) o.extent = o.extent->shifted(shift);
      o.motion.pretranslate(shift);
    }
    world_.grasp(held);
    gripper_ = o.extent ? std::clamp(std::min(o.extent->max.x() - o.extent->min.x(), o.extent->max.y() - o.extent->min.y()),
                                     0.0, settings_.gripperOpen)
                        : 0.0;
  }
  firstStep_ = r.firstStep;
  return {};
}

void SimulatedArm::stop() {
  if (running_) stopRequested_ = true;
}

std::vector<ExecutionEvent> SimulatedArm::advance(double dtSeconds) {
  std::vector<ExecutionEvent> out;
  out.swap(pending_);
  if (!running_) return out;
  if (stopRequested_) {
    const std::string where =
        motion_ ? " during step " + plan_.steps[static_cast<std::size_t>(step_)].id + " (at " +
                      percent(motion_->duration > 0 ? motion_->elapsed / motion_->duration : 0) +
                      "); the arm holds still where it is"
                : "";
    endRun(ExecutionEvent::Kind::Stopped, "stopped by the operator" + where, out);
    return out;
  }
  double left = std::isfinite(dtSeconds) && dtSeconds > 0 ? dtSeconds : 0;
  while (running_) {
    if (!motion_ && !beginStep(out)) break;
    left = runMotion(left, out);
    if (motion_ || left <= 0) break;
  }
  return out;
}

bool SimulatedArm::beginStep(std::vector<ExecutionEvent>& out) {
  const auto next = static_cast<std::size_t>(step_ + 1);
  if (next >= plan_.steps.size()) {
    endRun(ExecutionEvent::Kind::Finished, "all " + std::to_string(plan_.steps.size()) +
                                               " steps done", out);
    return false;
  }
  const plan::PlanStep& s = plan_.steps[next];
  std::string why = authority_->refusal(plan_, approvalId_);
  if (why.empty() && gate_) why = gate_(static_cast<int>(next));
  if (!why.empty()) {
    ExecutionEvent e = event(ExecutionEvent::Kind::Stopped,
                             "stopped before step " + s.id + ": " + why, 0);
    e.step = static_cast<int>(next);
    e.stepId = s.id;
    out.push_back(e);
    running_ = false;
    return false;
  }
  step_ = static_cast<int>(next);
  auto m = std::make_unique<Motion>();
  m->from = m->to = joints_;
  m->gripperFrom = m->gripperTo = gripper_;
  const Status planned = s.parse.ok() ? planStep(*s.parse.action, s.id, *m)
                                      : Status(makeError("'" + s.actionText +
                                                         "' is not an action of the plan language"));
  if (!planned) {
    endRun(ExecutionEvent::Kind::StepFailed, "step " + s.id + ": " + planned.error(), out);
    return false;
  }
  m->stalls = !faults_.stallStep.empty() && faults_.stallStep == s.id;
  const double duration = m->duration;
  motion_ = std::move(m);
  out.push_back(event(ExecutionEvent::Kind::StepStarted,
                      "step " + s.id + ": " + s.actionText + " (" +
                          plan::formatNumber(duration, 2) + " s)",
                      0));
  return true;
}

Status SimulatedArm::planStep(const plan::Action& a, const std::string& stepId,
                              Motion& m) const {
  if (!faults_.unreachableStep.empty() && faults_.unreachableStep == stepId)
    return makeError("the arm cannot reach the target: no joint solution within the limits "
                     "(simulated fault: IK forced to fail)");
  switch (a.kind) {
    case plan::ActionKind::MoveTo: {
      Eigen::Vector3d target;
      if (a.position) {
        target = *a.position;
      } else {
        const int i = scene_.find(a.object);
        if (i < 0) return makeError("move_to names '" + a.object + "', which is not in the scene");
        target = world_.objects[static_cast<std::size_t>(i)].position;
      }
      const Status st = planMove(toolPose(target, world_.toolRotation), a.speed, m);
      if (!st) return makeError("the arm cannot reach the target: " + st.error());
      return {};
    }
    case plan::ActionKind::Rotate: {
      if (!a.rotation) return makeError("rotate() gives no rotation");
      const Eigen::Matrix3d next = world_.toolRotation * plan::rotationMatrix(*a.rotation);
      const Eigen::Vector3d at = model_->forward(joints_).translation();
      const Status st = planMove(toolPose(at, next), a.speed, m);
      if (!st) return makeError("the arm cannot turn the tool there: " + st.error());
      m.toolRotation = next;
      return {};
    }
    case plan::ActionKind::Grasp: return planGrasp(a, stepId, m);
    case plan::ActionKind::Release:
      m.release = true;
      m.gripperTo = settings_.gripperOpen;
      m.duration = settings_.gripperSeconds * std::fabs(m.gripperTo - m.gripperFrom) /
                   settings_.gripperOpen;
      return {};
  }
  return makeError("unknown action");
}

Status SimulatedArm::planMove(const Eigen::Isometry3d& target, const std::optional<double>& speed,
                              Motion& m) const {
  auto q = model_->inverse(target, joints_);
  if (!q) return Error{q.error()};
  m.to = *q;
  double duration = 0;
  for (int j = 0; j < model_->joints(); ++j) {
    const double vmax = settings_.jointSpeedScale * model_->maxVelocities()[j];
    duration = std::max(duration, kSmoothstepPeak * std::fabs(m.to[j] - m.from[j]) / vmax);
  }
  if (speed && *speed > 0) {
    // The TCP's peak speed along the joint-space path: its steepest stretch times the profile's peak.
    double steepest = 0;
    Eigen::Vector3d prev = model_->forward(m.from).translation();
    for (int k = 1; k <= kPathSamples; ++k) {
      const double u = static_cast<double>(k) / kPathSamples;
      const Eigen::Vector3d p = model_->forward(m.from + u * (m.to - m.from)).translation();
      steepest = std::max(steepest, (p - prev).norm() * kPathSamples);
      prev = p;
    }
    duration = std::max(duration, kSmoothstepPeak * steepest / *speed);
  }
  m.duration = duration;
  return {};
}

Status SimulatedArm::planGrasp(const plan::Action& a, const std::string& stepId,
                               Motion& m) const {
  if (world_.gripperClosed)
    return makeError(world_.held >= 0
                         ? "the gripper already holds " +
                               scene_.objects[static_cast<std::size_t>(world_.held)].name
                         : "the gripper is already closed; release() first");
  const Eigen::Vector3d tcp = model_->forward(joints_).translation();
  int target = -1;
  int nearest = -1;
  double nearestD = 0;
  for (std::size_t i = 0; i < world_.objects.size(); ++i) {
    const double d = distanceToObject(world_.objects[i], tcp);
    if (nearest < 0 || d < nearestD) nearest = static_cast<int>(i), nearestD = d;
  }
  if (!a.object.empty()) {
    const int i = scene_.find(a.object);
    if (i < 0) return makeError("grasp names '" + a.object + "', which is not in the scene");
    if (distanceToObject(world_.objects[static_cast<std::size_t>(i)], tcp) <= settings_.graspReach)
      target = i;
  } else if (nearest >= 0 && nearestD <= settings_.graspReach) {
    target = nearest;
  }
  if (!faults_.missedGraspStep.empty() && faults_.missedGraspStep == stepId) {
    target = -1;
    m.failure = "grasp missed: the gripper closed on nothing (simulated fault)";
  } else if (target < 0) {
    m.failure = "grasp missed: the gripper closed on nothing at " + plan::formatPoint(tcp) +
                (nearest >= 0 ? "; the nearest object, " +
                                    scene_.objects[static_cast<std::size_t>(nearest)].name + ", is " +
                                    plan::formatNumber(nearestD) + " m away"
                              : "; the scene has no objects");
  }
  double width = 0;
  if (target >= 0) {
    const auto& o = world_.objects[static_cast<std::size_t>(target)];
    width = o.extent ? std::min(o.extent->max.x() - o.extent->min.x(),
                                o.extent->max.y() - o.extent->min.y())
                     : 2 * kMarkerRadius;
  }
  m.graspObject = target;
  m.gripperTo = std::clamp(width, 0.0, settings_.gripperOpen);
  m.duration =
      settings_.gripperSeconds * std::fabs(m.gripperTo - m.gripperFrom) / settings_.gripperOpen;
  return {};
}

double SimulatedArm::runMotion(double dt, std::vector<ExecutionEvent>& out) {
  Motion& m = *motion_;
  const double until = m.stalls ? 0.5 * m.duration : m.duration;
  if (dt >= until - m.elapsed) {
    dt -= std::max(0.0, until - m.elapsed);
    m.elapsed = until;
  } else {
    m.elapsed += dt;
    dt = 0;
  }
  applyPose(m.duration > 0 ? m.elapsed / m.duration : (m.stalls ? 0.5 : 1.0));
  if (m.stalls) {
    const double wait = faults_.stallTimeout - m.stalledFor;
    if (dt < wait) {
      m.stalledFor += dt;
      return 0;
    }
    dt -= std::max(0.0, wait);
    m.stalledFor = faults_.stallTimeout;
    endRun(ExecutionEvent::Kind::StepFailed,
           "step " + plan_.steps[static_cast<std::size_t>(step_)].id +
               ": stalled: the motion stopped at 50% and did not go on for " +
               plan::formatNumber(faults_.stallTimeout, 1) + " s (simulated fault)",
           out);
    return dt;
  }
  if (m.elapsed < m.duration) return 0;
  endStep(out);
  return dt;
}

void SimulatedArm::applyPose(double s) {
  const Motion& m = *motion_;
  const double k = smoothstep(s);
  gripper_ = m.gripperFrom + k * (m.gripperTo - m.gripperFrom);
  if (m.from == m.to) return;
  joints_ = m.from + k * (m.to - m.from);
  world_.moveEffector(model_->forward(joints_).translation());
}

void SimulatedArm::endStep(std::vector<ExecutionEvent>& out) {
  const Motion& m = *motion_;
  const std::string& id = plan_.steps[static_cast<std::size_t>(step_)].id;
  if (m.toolRotation) world_.toolRotation = *m.toolRotation;
  if (m.graspObject >= -1) {
    world_.grasp(m.graspObject);
    if (m.graspObject < 0) {
      endRun(ExecutionEvent::Kind::StepFailed, "step " + id + ": " + m.failure, out);
      return;
    }
  }
  if (m.release) world_.release();
  motion_.reset();
  out.push_back(event(ExecutionEvent::Kind::StepDone, "step " + id + " done", 1));
  if (static_cast<std::size_t>(step_) + 1 == plan_.steps.size())
    endRun(ExecutionEvent::Kind::Finished,
           "all " + std::to_string(plan_.steps.size()) + " steps done", out);
}

void SimulatedArm::endRun(ExecutionEvent::Kind kind, std::string message,
                          std::vector<ExecutionEvent>& out) {
  const double progress =
      motion_ && motion_->duration > 0 ? std::min(1.0, motion_->elapsed / motion_->duration) : 0;
  ExecutionEvent e = event(kind, std::move(message), progress);
  if (kind == ExecutionEvent::Kind::Finished) e.step = -1, e.stepId.clear();  // about the plan
  out.push_back(std::move(e));
  motion_.reset();
  running_ = false;
  stopRequested_ = false;
}

ExecutionEvent SimulatedArm::event(ExecutionEvent::Kind kind, std::string message,
                                   double progress) const {
  ExecutionEvent e;
  e.kind = kind;
  e.message = std::move(message);
  e.progress = progress;
  if (step_ >= 0 && static_cast<std::size_t>(step_) < plan_.steps.size()) {
    e.step = step_;
    e.stepId = plan_.steps[static_cast<std::size_t>(step_)].id;
  }
  return e;
}

ArmState SimulatedArm::state() const {
  ArmState s;
  s.joints = joints_;
  s.linkFrames = model_->linkFrames(joints_);
  s.tcp = s.linkFrames.back();
  s.gripperOpening = gripper_;
  if (world_.held >= 0) {
    s.heldObject = scene_.objects[static_cast<std::size_t>(world_.held)].name;
    s.heldPosition = world_.objects[static_cast<std::size_t>(world_.held)].position;
  }
  s.step = step_;
  if (motion_)
    s.stepProgress = motion_->duration > 0 ? std::min(1.0, motion_->elapsed / motion_->duration) : 0;
  else
    s.stepProgress = step_ >= 0 ? 1 : 0;
  return s;
}

}  // namespace gw::robot
