#include "document/execution_controller.h"
#include "core/qstring.h"

#include "robot/bound_plan.h"
#include "robot/operator_keys.h"

namespace gw::document {
namespace {

constexpr int kSimTickMs = 33;  // ~30 animation frames a second

}  // namespace

ExecutionController::ExecutionController(QObject* parent)
    : QObject(parent), arm_(std::make_shared<robot::ArmModel>(robot::ArmModel::panda())) {
  simTimer_.setInterval(kSimTickMs);
  connect(&simTimer_, &QTimer::timeout, this, [this] { tickSimulation(); });
}

ExecutionController::~ExecutionController() {
  // Nothing may outlive the workbench: the arm is stopped, but no one is told any more.
  blockSignals(true);
  if (running_) stop(tr("the workbench closed"));
}

void ExecutionController::setArmModel(std::shared_ptr<const robot::ArmModel> model) {
  if (model && !running_) arm_ = std::move(model);
}

Status ExecutionController::setTarget(const RobotTarget& target) {
  if (running_) return makeError("a plan is executing: stop it before changing the robot target");
  target_ = target;
  executor_.reset();
  client_.reset();
  if (target_.kind == RobotTarget::Kind::Rosbridge) {
    const QUrl url(qs(target_.url));
    if (!url.isValid() || (url.scheme() != "ws" && url.scheme() != "wss"))
      return makeError("rosbridge URL: expected ws://HOST:PORT, got '" + target_.url + "'");
    connectRosbridge();
  } else {
    emit linkStatus(true, targetDescription() + tr(": ready"));
  }
  return {};
}

void ExecutionController::connectRosbridge() {
  client_ = std::make_unique<rosbridge::RosbridgeClient>();
  executor_ = std::make_unique<rosbridge::RosbridgeExecutor>(*client_, authority_, target_.topics);
  if (gate_) executor_->setStepGate(gate_);
  connect(executor_.get(), &rosbridge::RosbridgeExecutor::progressed, this,
          [this](const robot::ExecutionEvent& e) { onEvent(e); });
  connect(client_.get(), &rosbridge::RosbridgeClient::stateChanged, this,
          [this](rosbridge::RosbridgeClient::State s) {
            using S = rosbridge::RosbridgeClient::State;
            emit linkStatus(s == S::Connected,
                            s == S::Connected    ? tr("connected to %1").arg(qs(target_.url))
                            : s == S::Connecting ? tr("connecting to %1 ...").arg(qs(target_.url))
                                                 : tr("not connected to %1").arg(qs(target_.url)));
          });
  connect(client_.get(), &rosbridge::RosbridgeClient::linkLost, this, [this](const QString& why) {
    emit linkStatus(false, tr("link to %1 lost: %2").arg(qs(target_.url), why));
  });
  client_->connectTo(QUrl(qs(target_.url)));
  emit linkStatus(false, tr("connecting to %1 ...").arg(qs(target_.url)));
}

QString ExecutionController::targetDescription() const {
  if (target_.kind == RobotTarget::Kind::Rosbridge)
    return tr("the robot at %1 (rosbridge)").arg(qs(target_.url));
  return tr("the simulated arm (%1)").arg(qs(arm_->name()));
}

Result<robot::Approval> ExecutionController::send(const PlanDraft& draft, const plan::Scene& scene,
                                                  const std::string& sceneJson,
                                                  const std::string& operatorName,
                                                  const SendOptions& options) {
  if (running_) return makeError("a plan is executing: stop it or wait for its end");
  if (!draft.canSend()) return makeError("not sent: " + draft.sendBlocker());
  // Refused before the approval is given and used up.
  if (target_.kind == RobotTarget::Kind::Rosbridge && (!client_ || !client_->isConnected()))
    return makeError("not sent: " + targetDescription().toStdString() + " is not connected");
  if (options.resume && (!options.settings || !options.settings->prefix ||
                         options.settings->prefix->skipSteps != options.resume->firstStep))
    return makeError("not sent: going on from step " + std::to_string(options.resume->firstStep + 1) +
                     " needs the verifier settings of that start (the executed prefix)");
  if (options.resume) {  // before the approval is given and used up: can the arm stand there?
    robot::SimulatedArm probe(arm_, scene, target_.faults);
    if (auto st = probe.resumeAt(*options.resume); !st) return makeError("not sent: " + st.error());
  }
  const plan::Plan written = draft.toPlan();
  const robot::BoundScene bound = robot::boundSceneInMemory(scene, sceneJson, options.cloudSha256);
  plan::VerifierSettings settings;
  if (options.settings) settings = *options.settings;
  else if (arm_) settings.reachable = robot::reachabilityCheck(arm_);
  const std::string configDir = options.configDir.empty() ? robot::defaultConfigDir() : options.configDir;
  const std::string armName = arm_ ? arm_->name() : "none";

  robot::ApprovalRequest request;
  request.plan = &written;
  request.scene = &bound;
  request.task = options.task;
  request.settings = settings;
  request.arm = armName;
  request.operatorName = operatorName;
  request.configDir = configDir;
  request.signing = robot::Signing::IfKeyExists;  // the workbench signs when the operator has a key
  auto approval = robot::approvePlan(request);
  if (!approval) return makeError("not sent: " + approval.error());

  const std::string ledgerPath = robot::defaultLedgerPath();  // the user's: no caller chooses another
  if (!ledger_ || ledger_->path() != ledgerPath) {
    auto opened = robot::ApprovalLedger::open(ledgerPath);
    if (!opened) return makeError("not sent: " + opened.error());
    ledger_ = std::move(opened).value();
  }
  robot::ExecutionRequest check;
  check.plan = &written;
  check.approval = &*approval;
  check.scene = &bound;
  check.settings = settings;
  check.arm = armName;
  check.operatorsDir = configDir + "/operators";
  check.allowUnsigned = options.allowUnsigned;
  check.ledger = ledger_.get();
  check.robot = target_.kind == RobotTarget::Kind::Rosbridge ? "rosbridge " + target_.url : "sim";
  auto checked = robot::checkForExecution(check);
  if (!checked) return makeError("not sent: " + checked.error());
  const plan::Plan& plan = checked->plan;

  authority_.grant(*approval);
  grantedRevision_ = draft.revision();
  currentStep_ = -1;
  sentPlan_ = plan;
  sentScene_ = scene;
  if (target_.kind == RobotTarget::Kind::Simulated) {
    sim_ = std::make_unique<robot::SimulatedArm>(arm_, scene, target_.faults);
    if (gate_) sim_->setStepGate(gate_);
    if (options.resume)
      if (auto st = sim_->resumeAt(*options.resume); !st) {
        authority_.revoke("the simulated arm cannot stand where the executed steps left it");
        sim_.reset();
        return makeError("not sent: " + st.error());
      }
    if (auto st = sim_->start(plan, approval->id, authority_); !st) {
      authority_.revoke("the simulated arm refused the plan");
      for (const auto& e : sim_->advance(0)) onEvent(e);
      return makeError(st.error());
    }
    setRunning(true);
    simClock_.start();
    simTimer_.start();
    tickSimulation();
  } else {
    setRunning(true);
    rosbridge::RunStart start;  // a resume sends steps firstStep+1.. and the prefix's record
    if (options.resume) start.firstStep = static_cast<int>(options.resume->firstStep);
    executor_->execute(plan, approval->id, start);
  }
  return approval;
}

void ExecutionController::draftChanged(const PlanDraft& draft) {
  const auto granted = authority_.current();
  if (!granted) return;
  std::string why;
  // A bound approval (version 2) holds the hash of the plan as written beside the bound one.
  const plan::Plan now = draft.toPlan();
  const bool planChanged = granted->version >= 2
                               ? robot::planContentHash(now) != granted->sourceSha256 ||
                                     static_cast<int>(now.steps.size()) != granted->steps
                               : !robot::approvalMismatch(now, *granted).empty();
  if (draft.revision() != grantedRevision_ || planChanged)
    why = "the plan or its scene changed after it was sent";
  else if (const std::string blocker = draft.holdBlocker(); !blocker.empty())
    why = "a step is no longer approved (" + blocker + ")";
  if (why.empty()) return;
  authority_.revoke(why);
  if (running_) stop(qs(why));
}

void ExecutionController::stop(const QString& why) {
  authority_.revoke(why.toStdString());
  if (sim_ && sim_->running()) {
    sim_->stop();
    tickSimulation();
  }
  if (executor_) executor_->stop();  // publishes a stop at once, running or not
}

std::optional<robot::ArmState> ExecutionController::armState() const {
  if (!sim_) return std::nullopt;
  return sim_->state();
}

void ExecutionController::setStepGate(std::function<std::string(int)> gate) {
  gate_ = std::move(gate);
  if (sim_) sim_->setStepGate(gate_);
  if (executor_) executor_->setStepGate(gate_);
}

void ExecutionController::advanceSimulation(double seconds) {
  if (!sim_) return;
  for (const auto& e : sim_->advance(seconds)) onEvent(e);
  emit armMoved();
}

void ExecutionController::tickSimulation() {
  if (!sim_) return;
  const double dt = simClock_.isValid() ? simClock_.restart() / 1000.0 : 0.0;
  advanceSimulation(dt * target_.simulationSpeed);
}

void ExecutionController::onEvent(const robot::ExecutionEvent& e) {
  using K = robot::ExecutionEvent::Kind;
  if (e.kind == K::StepStarted) {
    currentStep_ = e.step;
    if (sim_) ++simSteps_;
  }
  emit progressed(e);
  if (robot::isTerminal(e.kind)) {
    simTimer_.stop();
    authority_.revoke(std::string("the run ended (") + robot::executionEventName(e.kind) + ")");
    setRunning(false);
  }
}

void ExecutionController::setRunning(bool running) {
  if (running_ == running) return;
  running_ = running;
  emit runningChanged(running);
}

}  // namespace gw::document
