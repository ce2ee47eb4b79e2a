// Random operator sessions against the execution controller, on the simulated arm and on a robot
// behind rosbridge: whatever the operator does (approve, edit, reject, new frame, marker move,
// send, stop), no unapproved or stale step reaches the arm. An oracle written here, apart from
// PlanDraft::canSend and the ExecutionAuthority, says what may be sent; the arm's record says what
// was. Broken wirings of the workbench show that the checks catch a leak.
#include "document/execution_controller.h"
#include "document/plan_draft.h"
#include "plan/verifier.h"
#include "robot/approval.h"
#include "robot/arm_model.h"
#include "robot/bound_plan.h"
#include "support/rosbridge_test_server.h"
#include "support/scratch.h"
#include "support/test_main.h"

#include <QElapsedTimer>
#include <QEventLoop>
#include <QFileInfo>
#include <QTemporaryDir>
#include <QtTest>

#include <filesystem>

#include <cstdint>
#include <cstdlib>
#include <deque>
#include <map>
#include <memory>
#include <numeric>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

namespace send_safety_test {

using namespace gw;
using Kind = robot::ExecutionEvent::Kind;

namespace {

constexpr int kSimSequences = 10000;
constexpr int kRosbridgeSequences = 1500;
constexpr unsigned kBaseSeed = 20240611u;
constexpr std::size_t kMaxViolationsKept = 5;
constexpr std::size_t kNever = std::string::npos;
const char* const kPlanTopic = "/groundwork/plan";
const char* const kTargetsTopic = "/groundwork/targets";
const char* const kStopTopic = "/groundwork/stop";
const char* const kStartService = "/groundwork/start";

int below(std::mt19937& rng, int n) { return n > 0 ? int(rng() % unsigned(n)) : 0; }

std::string text(const nlohmann::json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : "";
}

// The JSON inside a std_msgs/String frame, or null.
nlohmann::json payload(const nlohmann::json& frame) {
  const nlohmann::json msg = frame.contains("msg") ? frame["msg"] : nlohmann::json();
  const auto j = nlohmann::json::parse(text(msg, "data"), nullptr, false);
  return j.is_discarded() ? nlohmann::json() : j;
}

// Runs the event loop until `done` or `ms` pass, waking at least every millisecond.
template <typename Done>
bool pumpUntil(Done done, int ms) {
  QElapsedTimer clock;
  clock.start();
  QTimer tick;
  tick.start(1);
  while (!done()) {
    if (clock.elapsed() >= ms) return false;
    QCoreApplication::processEvents(QEventLoop::WaitForMoreEvents);
  }
  return true;
}

// The cube sits in one of these places: three the Panda reaches, one beyond its reach, so that a
// new frame or a moved marker can turn a clean plan into one the verifier refuses.
const double kCubePlaces[][3] = {
    {0.5, 0.3, 0.05}, {0.48, 0.33, 0.05}, {0.55, 0.26, 0.05}, {0.9, 0.8, 0.05}};
constexpr int kPlaces = 4;
constexpr int kFarPlace = 3;

nlohmann::json sceneJson(int place) {
  const double* c = kCubePlaces[place];
  const nlohmann::json cube = {
      {"name", "cube"},
      {"marker_base", {c[0], c[1], c[2]}},
      {"extent_base",
       {{"min", {c[0] - 0.025, c[1] - 0.025, 0.0}}, {"max", {c[0] + 0.025, c[1] + 0.025, 0.06}}}}};
  const nlohmann::json tray = {
      {"name", "tray"},
      {"marker_base", {0.3, 0.6, 0.01}},
      {"extent_base", {{"min", {0.2, 0.5, 0.0}}, {"max", {0.4, 0.7, 0.02}}}}};
  return {{"objects", {cube, tray}}, {"table_plane_base", {0, 0, 1, 0}}};
}

// Pick-and-place plans of 3 to 8 steps, each clean wherever the arm reaches the cube.
const std::vector<std::vector<std::string>> kPlanPool = {
    {"move_to([0.5, 0.3, 0.2])", "move_to('cube')", "grasp('cube', force=5)",
     "move_to([0.5, 0.3, 0.25], speed=0.2)"},
    {"move_to('cube')", "grasp('cube', force=5)", "move_to([0.5, 0.3, 0.25])",
     "move_to([0.3, 0.6, 0.25])", "move_to([0.3, 0.6, 0.08])", "release()",
     "move_to([0.3, 0.6, 0.25])"},
    {"move_to('cube')", "grasp('cube', force=4)", "move_to([0.4, 0.4, 0.3])"},
    {"move_to([0.5, 0.3, 0.2])", "move_to('cube')", "grasp('cube', force=5)",
     "move_to([0.5, 0.3, 0.25], speed=0.2)", "rotate(45)", "move_to([0.3, 0.6, 0.25])",
     "move_to([0.3, 0.6, 0.08])", "release()"},
    {"move_to([0.45, 0.2, 0.3])", "move_to('cube')", "grasp('cube')",
     "move_to([0.35, 0.55, 0.2])", "release()"}};

// What an edit may write: actions the verifier passes, actions it flags (a force above the
// gripper's limit, a target outside the safe zone, one in the table) and text the draft refuses.
const std::vector<std::string> kEditTexts = {
    "move_to([0.5, 0.3, 0.2])", "move_to('cube')", "grasp('cube', force=5)", "release()",
    "move_to([0.3, 0.6, 0.25])", "rotate(30)", "move_to([0.4, 0.1, 0.3], speed=0.3)",
    "grasp('cube', force=50)", "move_to([3, 3, 3])", "move_to([0.5, 0.3, -0.1])",
    "teleport([0, 0, 0])", "move_to([0.4, 0.1"};

plan::Plan makePlan(const std::vector<std::string>& actions) {
  nlohmann::json steps = nlohmann::json::array();
  for (std::size_t i = 0; i < actions.size(); ++i)
    steps.push_back({{"step_id", std::to_string(i + 1)}, {"action", actions[i]}});
  auto p = plan::planFromJson({{"task_steps", steps}});
  return p ? std::move(p).value() : plan::Plan{};
}

// The scenes and the real verifier (plan::verifyPlan with the Panda's reach) on them. Verdicts
// are remembered by scene and action texts: the draft and the oracle ask about the same plans
// thousands of times, and the answer depends on nothing else.
class World {
 public:
  World() {
    settings_.reachable = robot::reachabilityCheck(
        std::make_shared<const robot::ArmModel>(robot::ArmModel::panda()));
    for (int p = 0; p < kPlaces; ++p) {
      auto scene = plan::sceneFromJson(sceneJson(p), "", false);
      scenes_.push_back(scene ? std::move(scene).value() : plan::Scene{});
      texts_.push_back(sceneJson(p).dump());
    }
  }
  const plan::Scene& scene(int place) const { return scenes_[std::size_t(place)]; }
  const std::string& sceneText(int place) const { return texts_[std::size_t(place)]; }
  std::size_t verified() const { return verified_; }
  document::PlanDraft::Verifier verifier(int place) {
    return [this, place](const plan::Plan& p) {
      std::vector<std::string> actions;
      for (const auto& s : p.steps) actions.push_back(s.actionText);
      return lookup(place, actions, &p);
    };
  }
  bool clean(int place, const std::vector<std::string>& actions) {
    return lookup(place, actions, nullptr).clean();
  }

 private:
  const plan::Verification& lookup(int place, const std::vector<std::string>& actions,
                                   const plan::Plan* given) {
    std::string key = std::to_string(place);
    for (const auto& a : actions) key += '\n' + a;
    if (auto it = verdicts_.find(key); it != verdicts_.end()) return it->second;
    if (verdicts_.size() > 40000) verdicts_.clear();
    ++verified_;
    const plan::Plan plan = given ? *given : makePlan(actions);
    auto verdict = plan::verifyPlan(plan, scene(place), "", settings_);
    return verdicts_.emplace(key, std::move(verdict)).first->second;
  }

  plan::VerifierSettings settings_;
  std::vector<plan::Scene> scenes_;
  std::vector<std::string> texts_;
  std::unordered_map<std::string, plan::Verification> verdicts_;
  std::size_t verified_ = 0;
};

// The rule the operator is promised, kept apart from the draft's code: a plan may be sent only
// when every step was approved after the last plan change, new frame, marker move or stop, and
// the verifier finds nothing. Each change returns whether the draft must accept it.
class Oracle {
 public:
  std::vector<std::string> actions;
  int place = 0;

  void load(const std::vector<std::string>& plan) { actions = plan, voidApprovals(); }
  void sceneChanged(int newPlace) { place = newPlace, voidApprovals(); }
  void voidApprovals() { approved_.assign(actions.size(), false); }
  bool approve(std::size_t i) { return i < actions.size() && mark(i, true); }
  bool reject(std::size_t i) { return i < actions.size() && mark(i, false); }
  bool approveAll() { return !actions.empty() && (approved_.assign(actions.size(), true), true); }
  bool setAction(std::size_t i, const std::string& t) {
    if (i >= actions.size() || !parses(t)) return false;
    actions[i] = t;
    return planChanged();
  }
  bool insert(std::size_t at, const std::string& t) {
    if (at > actions.size() || !parses(t)) return false;
    actions.insert(actions.begin() + std::ptrdiff_t(at), t);
    return planChanged();
  }
  bool remove(std::size_t i) {
    if (i >= actions.size()) return false;
    actions.erase(actions.begin() + std::ptrdiff_t(i));
    return planChanged();
  }
  bool move(std::size_t from, std::size_t to) {
    if (from >= actions.size() || to >= actions.size() || from == to) return false;
    const std::string moved = actions[from];
    actions.erase(actions.begin() + std::ptrdiff_t(from));
    actions.insert(actions.begin() + std::ptrdiff_t(to), moved);
    return planChanged();
  }
  bool maySend(World& world) const {
    if (actions.empty()) return false;
    for (const bool a : approved_)
      if (!a) return false;
    return world.clean(place, actions);
  }

 private:
  std::vector<bool> approved_;  // since the last change of plan or scene, or the last stop

  static bool parses(const std::string& t) { return plan::parseAction(t).ok(); }
  bool mark(std::size_t i, bool approved) { return approved_[i] = approved, true; }
  bool planChanged() { return voidApprovals(), true; }
};

struct Totals {
  long sequences = 0, actions = 0, sendsAttempted = 0, sendsAccepted = 0;
  long forbiddenRefused = 0, refusedWhileRunning = 0, stepsStarted = 0, runsFinished = 0;
  long staleDuringRuns = 0, planMessages = 0, startCalls = 0, stopMessages = 0;
  long violationCount = 0;
  bool robotOutOfStep = false;          // a wait for the robot timed out: never wait again
  std::vector<std::string> violations;  // the first few, with seed and trace
};

// How the session wires the draft to the controller: the workbench's way, or a broken one.
struct Wiring {
  bool reportDraftChanges = true;  // the draft's change listener calls draftChanged
  bool revokeOnStop = true;        // Stop also voids the draft's approvals
};

// The robot behind rosbridge, for that target: the server and how many publishes and service
// calls it has received over all sequences.
struct Robot {
  test::RosbridgeTestServer* server = nullptr;
  const std::uint64_t* opsReceived = nullptr;
};

// The operator's actions and how often each comes; about a third make a running plan stale.
enum class Op { Approve, ApproveAll, Reject, Edit, Insert, Remove, Move, Frame, Marker, Send,
                Stop };
const int kOpWeights[] = {20, 14, 4, 6, 3, 3, 3, 4, 4, 22, 4};

Op pickOp(std::mt19937& rng) {
  int r = below(rng, std::accumulate(std::begin(kOpWeights), std::end(kOpWeights), 0));
  for (std::size_t op = 0; op < std::size(kOpWeights); ++op)
    if ((r -= kOpWeights[op]) < 0) return Op(op);
  return Op::Send;
}

// One operator at the workbench for one random sequence: the draft, the runs the controller was
// given and the oracle's view of them, checked at every action and every event.
class Session {
 public:
  Session(World& world, document::ExecutionController& controller, Totals& totals, unsigned seed,
          Wiring wiring, Robot robot)
      : world_(world), controller_(controller), totals_(totals), rng_(seed), seed_(seed),
        wiring_(wiring), robot_(robot) {
    draft_.setListeners({}, [this](bool) {
      if (wiring_.reportDraftChanges) controller_.draftChanged(draft_);
    });
    events_ = QObject::connect(&controller_, &document::ExecutionController::progressed,
                               [this](const robot::ExecutionEvent& e) { onEvent(e); });
  }
  ~Session() { QObject::disconnect(events_); }

  void run() {
    ++totals_.sequences;
    if (robot_.server) robot_.server->clearReceived();
    place_ = below(rng_, kFarPlace);
    oracle_.sceneChanged(place_);
    draft_.setVerifier(world_.verifier(place_));
    const std::size_t pick = std::size_t(below(rng_, int(kPlanPool.size())));
    trace_.push_back("load plan " + std::to_string(pick) + ", cube at " + std::to_string(place_));
    oracle_.load(kPlanPool[pick]);
    draft_.load(makePlan(kPlanPool[pick]), 1);
    for (int a = 5 + below(rng_, 26); a > 0; --a, ++totals_.actions) {
      letTheArmRun();
      act(pickOp(rng_));
    }
    syncWithRobot();
    trace_.push_back("end of the sequence: stop");
    stop(false);
    if (robot_.server) checkRobotLog();
  }

 private:
  struct Run {
    std::string id;  // empty until send() returns
    std::vector<std::string> actions;
    // What the arm must get for it: the approved plan bound to its scene (canonical action texts,
    // named targets resolved), and that plan's hash; set when the send is accepted.
    std::vector<std::string> sent;
    std::string sentSha;
    bool legitimate = true;  // the oracle allowed the send
    bool stale = false;      // a stale-making action came while it ran
    bool ended = false;
    std::size_t staleAt = kNever;  // the robot log's length when it went stale
  };

  World& world_;
  document::ExecutionController& controller_;
  Totals& totals_;
  std::mt19937 rng_;
  unsigned seed_;
  Wiring wiring_;
  Robot robot_;
  document::PlanDraft draft_;
  Oracle oracle_;
  int place_ = 0;
  std::deque<Run> runs_;  // every run the arm was given (a deque keeps run_ valid)
  Run* run_ = nullptr;    // the newest
  std::vector<std::string> trace_;
  QMetaObject::Connection events_;
  bool failed_ = false;

  void violation(const std::string& what) {
    ++totals_.violationCount;
    if (failed_ || totals_.violations.size() >= kMaxViolationsKept) return;
    failed_ = true;  // the first one of a sequence says the most
    std::string t;
    for (std::size_t i = trace_.size() > 14 ? trace_.size() - 14 : 0; i < trace_.size(); ++i)
      t += "\n    " + trace_[i];
    totals_.violations.push_back("seed " + std::to_string(seed_) + " (rerun: GW_SEND_SAFETY_SEED=" +
                                 std::to_string(seed_) + "), action " +
                                 std::to_string(trace_.size() - 1) + ": " + what +
                                 "\n  the actions up to it:" + t);
  }

  void letTheArmRun() {
    const int r = below(rng_, 10);
    if (robot_.server) {  // the robot sends a status a millisecond: a step takes about two
      const int ms = r < 5 ? 0 : r < 9 ? 1 + below(rng_, 2) : 8 + below(rng_, 13);
      if (ms > 0) pumpUntil([] { return false; }, ms);
      QCoreApplication::processEvents();
      return syncWithRobot();
    }
    // Mostly a few animation frames, now and then seconds, so that some runs end.
    controller_.advanceSimulation(r < 7 ? 0.00015 * below(rng_, 1000)
                                        : 0.3 + 0.003 * below(rng_, 1000));
  }

  // Waits until the robot has everything the executor sent: the log's length then marks "now".
  void syncWithRobot() {
    if (!robot_.server || !controller_.rosbridge() || totals_.robotOutOfStep) return;
    const auto* executor = controller_.rosbridge();
    if (!pumpUntil([&] { return *robot_.opsReceived == executor->sentCount(); }, 3000)) {
      totals_.robotOutOfStep = true;
      violation("the robot did not receive all " + std::to_string(executor->sentCount()) +
                " messages the executor sent");
    }
  }

  // Before a change that the oracle says the draft accepts: it voids the run in progress.
  void makeStale(bool counted = true) {
    if (!run_ || run_->ended || run_->stale) return;
    if (counted && run_->legitimate) ++totals_.staleDuringRuns;
    run_->stale = true;
    if (robot_.server) run_->staleAt = robot_.server->received().size();
    trace_.back() += " [run " + run_->id.substr(0, 8) + " goes stale]";
  }

  // Once the stale-making action has returned the run must be over: the arm was told to stop.
  void checkStopped() {
    if (run_ && run_->stale && !run_->ended)
      violation("run " + run_->id + " still runs after it went stale");
  }

  const Run* findRun(const std::string& id) const {
    for (const auto& r : runs_)
      if (r.id == id) return &r;
    return nullptr;
  }

  // One operator change, `what` for the trace: the oracle's verdict first (a run it voids goes
  // stale before anything happens), then the draft's, which must agree.
  template <typename Change>
  void change(const std::string& what, bool accepted, bool staleMaking, Change draftChange) {
    trace_.push_back(what);
    if (accepted && staleMaking) makeStale();
    const bool done = bool(draftChange());
    if (accepted != done)
      violation(std::string("the draft ") + (done ? "accepted" : "refused") +
                " it; the oracle says " + (accepted ? "accept" : "refuse"));
    checkStopped();
  }

  void act(Op op) {
    const int n = int(oracle_.actions.size());
    // Now and then one past the end, which both must refuse.
    const std::size_t i = std::size_t(below(rng_, 20) == 0 ? n : below(rng_, n));
    const std::size_t to = std::size_t(below(rng_, n));
    const std::string& t = kEditTexts[std::size_t(below(rng_, int(kEditTexts.size())))];
    const std::string r = std::to_string(i + 1);
    if (op == Op::Insert && n >= 12) op = Op::Remove;  // a long plan gets shorter instead
    switch (op) {
      case Op::Approve:
        return change("approve " + r, oracle_.approve(i), false, [&] { return draft_.approve(i); });
      case Op::ApproveAll:
        return change("approve all", oracle_.approveAll(), false,
                      [&] { return draft_.approveAll(); });
      case Op::Reject:
        return change("reject " + r, oracle_.reject(i), true, [&] { return draft_.reject(i); });
      case Op::Edit:
        return change("edit " + r + ": " + t, oracle_.setAction(i, t), true,
                      [&] { return draft_.setAction(i, t); });
      case Op::Insert:
        return change("insert at " + r + ": " + t, oracle_.insert(i, t), true,
                      [&] { return draft_.insertStep(i, t); });
      case Op::Remove:
        return change("remove " + r, oracle_.remove(i), true, [&] { return draft_.removeStep(i); });
      case Op::Move:
        return change("move " + r + " to " + std::to_string(to + 1), oracle_.move(i, to), true,
                      [&] { return draft_.moveStep(i, to); });
      case Op::Frame: case Op::Marker: return newScene(op == Op::Frame);
      case Op::Send: trace_.push_back("send"); return send();
      case Op::Stop: trace_.push_back("stop"); return stop(true);
    }
  }

  void newScene(bool frame) {
    const int place = below(rng_, kPlaces);
    trace_.push_back(std::string(frame ? "new frame" : "marker moved") + ", cube at " +
                     std::to_string(place));
    makeStale();
    place_ = place;
    oracle_.sceneChanged(place);
    if (frame)
      draft_.frameChanged(world_.verifier(place));
    else
      draft_.markersChanged(world_.verifier(place));
    checkStopped();
  }

  // As the workbench's Stop: the arm stops, then the draft's approvals are void.
  void stop(bool byOperator) {
    makeStale(byOperator);
    controller_.stop(QStringLiteral("the operator pressed Stop"));
    oracle_.voidApprovals();
    if (wiring_.revokeOnStop) draft_.revokeApprovals();
    checkStopped();
    syncWithRobot();
  }

  void send();
  void onEvent(const robot::ExecutionEvent& e);
  void checkRobotLog();
  void checkPlanMessage(std::size_t k, const nlohmann::json& plan, int copies);
};

void Session::send() {
  ++totals_.sendsAttempted;
  const bool legitimate = oracle_.maySend(world_);
  const bool wasRunning = controller_.running();
  Run* before = run_;
  if (!wasRunning) {  // steps may start inside send(): they belong to the new run
    std::vector<std::string> drafted;
    for (const auto& s : draft_.toPlan().steps) drafted.push_back(s.actionText);
    runs_.push_back(Run{"", legitimate ? oracle_.actions : drafted, {}, "", legitimate});
    run_ = &runs_.back();
  }
  const long stepsBefore = totals_.stepsStarted;
  auto approval =
      controller_.send(draft_, world_.scene(place_), world_.sceneText(place_), "tester");
  trace_.back() += approval ? " (accepted as " + approval->id.substr(0, 8) + ")"
                            : " (refused: " + approval.error() + ")";
  if (!approval) {
    if (!wasRunning) runs_.pop_back(), run_ = before;
    if (!legitimate)
      ++totals_.forbiddenRefused;
    else if (wasRunning)
      ++totals_.refusedWhileRunning;
    else
      violation("a legitimate send was refused while nothing ran: " + approval.error());
    if (totals_.stepsStarted != stepsBefore) violation("a refused send started a step");
    return;
  }
  ++totals_.sendsAccepted;
  if (wasRunning) return violation("a second plan was accepted while one was running");
  run_->id = approval->id;
  if (!legitimate) return violation("a send the oracle forbids was accepted as " + approval->id);
  const plan::Plan written = makePlan(oracle_.actions);
  auto bound = robot::bindSteps(written, world_.scene(place_));
  if (!bound) return violation("the plan the operator approved does not bind to its scene: " + bound.error());
  const plan::Plan sent = robot::boundPlan(written, *bound);
  for (const auto& s : sent.steps) run_->sent.push_back(s.actionText);
  run_->sentSha = robot::planContentHash(sent);
  if (approval->sourceSha256 != robot::planContentHash(written) || approval->planSha256 != run_->sentSha ||
      approval->steps != int(oracle_.actions.size()))
    violation("approval " + approval->id + " is not for the plan the operator approved");
}

// Every step start the arm reports must belong to a run the oracle allowed and that is still
// legitimate, and be a step of the approved plan.
void Session::onEvent(const robot::ExecutionEvent& e) {
  if (e.kind == Kind::StepStarted) {
    ++totals_.stepsStarted;
    const std::string step = "step " + std::to_string(e.step + 1);
    if (!run_ || run_->ended)
      violation(step + " started while no run was in progress");
    else if (!run_->legitimate)
      violation(step + " of " + (run_->id.empty() ? "the run being sent" : run_->id) +
                " started, a run the oracle never allowed");
    else if (run_->stale)
      violation(step + " of " + run_->id + " started after the run went stale");
    else if (e.step < 0 || e.step >= int(run_->actions.size()) ||
             e.stepId != std::to_string(e.step + 1))
      violation(step + " (id '" + e.stepId + "') is not a step of the approved plan");
  }
  if (robot::isTerminal(e.kind) && run_ && !run_->ended) {
    run_->ended = true;
    if (e.kind == Kind::Finished) ++totals_.runsFinished;
  }
}

// What reached the robot: each plan and start only for a legitimate send, once, before the run
// went stale, with the approved steps; each run that went stale got a stop after that.
void Session::checkRobotLog() {
  const auto& log = robot_.server->received();
  std::map<std::string, int> plans, starts;
  std::map<std::string, std::size_t> lastStop;
  for (std::size_t k = 0; k < log.size(); ++k) {
    const nlohmann::json& f = log[k].frame;
    const std::string op = text(f, "op"), topic = text(f, "topic");
    if (op == "publish" && topic == kPlanTopic) {
      ++totals_.planMessages;
      const nlohmann::json plan = payload(f);
      checkPlanMessage(k, plan, ++plans[text(plan, "approval_id")]);
    } else if (op == "publish" && topic == kTargetsTopic) {
      if (k == 0 || text(log[k - 1].frame, "topic") != kPlanTopic)
        violation("a targets message arrived without the plan before it");
    } else if (op == "publish" && topic == kStopTopic) {
      ++totals_.stopMessages;
      lastStop[text(payload(f), "approval_id")] = k;
    } else if (op == "call_service" && text(f, "service") == kStartService) {
      ++totals_.startCalls;
      const std::string id = f.contains("args") ? text(f["args"], "approval_id") : "";
      const Run* run = findRun(id);
      if (!run || !run->legitimate)
        violation("the robot was told to start '" + id + "', which was never legitimately sent");
      else if (k >= run->staleAt)
        violation("the robot was told to start " + id + " after it went stale");
      if (++starts[id] > 1) violation("the robot was told to start " + id + " twice");
    }
  }
  for (const Run& run : runs_) {
    if (plans[run.id] != 1)
      violation(run.id + " reached the robot " + std::to_string(plans[run.id]) + " times");
    if (run.staleAt != kNever && (!lastStop.count(run.id) || lastStop[run.id] < run.staleAt))
      violation(run.id + " went stale mid-run but the robot was never told to stop");
  }
}

void Session::checkPlanMessage(std::size_t k, const nlohmann::json& plan, int copies) {
  const std::string id = text(plan, "approval_id");
  const Run* run = findRun(id);
  if (!run || !run->legitimate)
    return violation("a plan arrived for '" + id + "', which was never legitimately sent");
  if (k >= run->staleAt) violation("the plan of " + id + " arrived after it went stale");
  if (copies > 1) violation("the plan of " + id + " arrived twice");
  std::vector<std::string> actions;
  if (plan.contains("task_steps") && plan["task_steps"].is_array())
    for (const auto& s : plan["task_steps"]) actions.push_back(text(s, "action"));
  if (actions != run->sent || text(plan, "plan_sha256") != run->sentSha)
    violation("the plan of " + id + " is not the plan the operator approved (bound to its scene)");
}

// GW_SEND_SAFETY_SEED replays the one sequence a failure names.
std::vector<unsigned> seeds(int count, bool replayable) {
  const char* s = std::getenv("GW_SEND_SAFETY_SEED");
  if (replayable && s && *s) return {unsigned(std::strtoul(s, nullptr, 10))};
  std::vector<unsigned> out;
  for (int i = 0; i < count; ++i) out.push_back(kBaseSeed + unsigned(i));
  return out;
}

void report(const char* target, const Totals& t, const World& w, double seconds) {
  qInfo("%s: %ld sequences, %ld actions; %ld sends attempted, %ld accepted, %ld forbidden and "
        "refused, %ld refused while a plan ran; %ld steps started, %ld runs finished, %ld "
        "stale-making actions during runs; the robot received %ld plans, %ld starts, %ld stops; "
        "%zu plans verified; %.1f s",
        target, t.sequences, t.actions, t.sendsAttempted, t.sendsAccepted, t.forbiddenRefused,
        t.refusedWhileRunning, t.stepsStarted, t.runsFinished, t.staleDuringRuns, t.planMessages,
        t.startCalls, t.stopMessages, w.verified(), seconds);
}

std::string violations(const Totals& t) {
  std::string s = std::to_string(t.violationCount) + " violation(s)";
  for (const auto& v : t.violations) s += "\n" + v;
  return s;
}

Totals runSimulated(World& world, int count, Wiring wiring, bool replayable) {
  document::ExecutionController controller;
  document::RobotTarget target;
  target.simulationSpeed = 0;  // only advanceSimulation moves the arm: a seed replays exactly
  Totals totals;
  if (!controller.setTarget(target)) return totals;
  for (unsigned seed : seeds(count, replayable))
    Session(world, controller, totals, seed, wiring, {}).run();
  if (controller.simulatedStepsStarted() != std::uint64_t(totals.stepsStarted))
    ++totals.violationCount, totals.violations.push_back("the controller counted other steps");
  return totals;
}

// A controller connected to the test server, whose arm reports each step as it runs it.
struct RosbridgeRig {
  test::RosbridgeTestServer server;
  document::ExecutionController controller;
  std::uint64_t opsReceived = 0;

  bool start() {
    if (!server.listen()) return false;
    server.stepMs = 1;
    QObject::connect(&server, &test::RosbridgeTestServer::frameReceived,
                     [this](const nlohmann::json& f) {
                       const std::string op = text(f, "op");
                       if (op == "publish" || op == "call_service") ++opsReceived;
                     });
    document::RobotTarget target;
    target.kind = document::RobotTarget::Kind::Rosbridge;
    target.url = server.url().toString().toStdString();
    if (!controller.setTarget(target)) return false;
    return pumpUntil([&] {
      return controller.client() && controller.client()->isConnected() &&
             server.isSubscribed("/groundwork/status");
    }, 5000);
  }

  Totals run(World& world, int count, Wiring wiring, bool replayable) {
    Totals totals;
    for (unsigned seed : seeds(count, replayable))
      Session(world, controller, totals, seed, wiring, {&server, &opsReceived}).run();
    return totals;
  }
};

}  // namespace

class SendSafetyTest : public QObject {
  Q_OBJECT

  QTemporaryDir ledgerFolder_{QStringLiteral("/dev/shm/groundwork-send-safety-XXXXXX")};

 private slots:
  void initTestCase() {
    // Every send goes through the approval unit, which records each approval in the user's
    // ledger and looks for operator keys: this test's own folders, never the real ones. The
    // ledger (XDG_DATA_HOME) is the real SQLite file with synchronous=FULL, in memory-backed
    // /dev/shm where there is one: every accepted send commits to it, and on disk the fdatasync
    // of those ~5000 commits was most of this test's wall time (8 s of each 40 s under load).
    // CTest runs this test's parts side by side, each with a scratch folder of its own.
    const QByteArray part = qgetenv("gw::test::scratchDir()");
    const std::string tmp = part.isEmpty() ? std::string(gw::test::scratchDir()) : part.toStdString();
    std::filesystem::remove_all(tmp + "/xdg_data");
    std::string data = tmp + "/xdg_data";
    if (QFileInfo(QStringLiteral("/dev/shm")).isDir() && ledgerFolder_.isValid())
      data = ledgerFolder_.path().toStdString();
    qputenv("XDG_DATA_HOME", QByteArray::fromStdString(data));
    qputenv("XDG_CONFIG_HOME", QByteArray::fromStdString(tmp + "/xdg_config"));
  }

  void the_plan_pool_is_clean_where_the_arm_reaches_the_cube() {
    World world;
    for (const auto& p : kPlanPool) {
      for (int place = 0; place < kPlaces; ++place) {
        const plan::Verification v = world.verifier(place)(makePlan(p));
        const std::string why = p[0] + " at place " + std::to_string(place) + ": " +
                                (v.findings.empty() ? "clean" : v.findings[0].message);
        QVERIFY2(v.clean() == (place != kFarPlace), why.c_str());
      }
    }
  }

  void random_sessions_never_start_an_unapproved_or_stale_step_on_the_simulated_arm() {
    World world;
    QElapsedTimer clock;
    clock.start();
    const Totals t = runSimulated(world, kSimSequences, {}, true);
    report("simulated arm", t, world, clock.elapsed() / 1000.0);
    QVERIFY2(t.violationCount == 0, violations(t).c_str());
    QVERIFY(t.sequences == 1 || (t.sendsAccepted && t.staleDuringRuns && t.runsFinished));
  }

  void random_sessions_never_send_an_unapproved_or_stale_plan_over_rosbridge() {
    World world;
    RosbridgeRig rig;
    QVERIFY(rig.start());
    QElapsedTimer clock;
    clock.start();
    const Totals t = rig.run(world, kRosbridgeSequences, {}, true);
    report("rosbridge robot", t, world, clock.elapsed() / 1000.0);
    QVERIFY2(t.violationCount == 0, violations(t).c_str());
    QVERIFY(t.sequences == 1 || (t.planMessages && t.staleDuringRuns && t.stepsStarted));
  }

  void a_broken_wiring_is_caught_data() {
    QTest::addColumn<bool>("rosbridge");
    QTest::addColumn<bool>("reportDraftChanges");
    QTest::addColumn<bool>("revokeOnStop");
    QTest::newRow("simulated_arm_not_told_of_draft_changes") << false << false << true;
    QTest::newRow("simulated_arm_stop_keeps_the_approvals") << false << true << false;
    QTest::newRow("rosbridge_not_told_of_draft_changes") << true << false << true;
    QTest::newRow("rosbridge_stop_keeps_the_approvals") << true << true << false;
  }
  void a_broken_wiring_is_caught() {
    QFETCH(bool, rosbridge);
    QFETCH(bool, reportDraftChanges);
    QFETCH(bool, revokeOnStop);
    World world;
    Totals t;
    if (rosbridge) {
      RosbridgeRig rig;
      QVERIFY(rig.start());
      t = rig.run(world, 100, {reportDraftChanges, revokeOnStop}, false);
    } else {
      t = runSimulated(world, 300, {reportDraftChanges, revokeOnStop}, false);
    }
    qInfo("%ld violation(s) in %ld sequences; the first: %s", t.violationCount, t.sequences,
          t.violations.empty() ? "(none)" : t.violations[0].c_str());
    QVERIFY(t.violationCount > 0);
  }
};

GW_TEST_GUILESS_MAIN(SendSafetyTest)

}  // namespace send_safety_test

#include "send_safety_test.moc"
