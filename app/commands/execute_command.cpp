// `groundwork execute`: runs an approved plan on the simulated arm or on a robot behind rosbridge
// and prints one JSON line per execution event. The approval unit (robot/approval_unit.h) decides:
// nothing is sent unless the approval matches the plan as written (content hash) and as parsed
// (canonical texts, resolved targets), the scene file and its obstacle cloud are the approved
// ones, the verifier settings and the arm are the approved ones, the approval has not expired nor
// been used before (the per-user ledger records it, whatever archive is named), its signature
// holds and is its operator's (required once operators' keys exist, unless --allow-unsigned), and
// the verifier still passes the plan; every refusal names its reason and exits 1. What runs and is
// sent is the bound plan: canonical texts, coordinates for names. --watch takes a newer view of the
// cell after K steps and stops the arm (simulated, or behind rosbridge) before its next step when the
// change matters to the rest of the plan (plan/scene_change.h), with a scene_changed event and exit code 3.
// --from-step N runs steps N.. of a plan whose first N-1 have run (approved with the same
// --from-step, commands/from_step.h): the simulated arm starts where they left it; a robot behind
// rosbridge is where step N-1 left it (the operator's word, given by approving with --from-step)
// and is sent only steps N.. with their own ids, from_step, the prefix steps and their hash.
#include "commands/approval_inputs.h"
#include "commands/cli.h"
#include "core/numbers.h"
#include "commands/commands.h"
#include "commands/from_step.h"
#include "commands/plan_inputs.h"
#include "core/files.h"
#include "core/json_geometry.h"
#include "core/json_limits.h"
#include "document/input_source.h"
#include "document/scene_state.h"
#include "plan/scene_change.h"
#include "rosbridge/rosbridge_client.h"
#include "rosbridge/rosbridge_executor.h"
#include "robot/approval_unit.h"
#include "robot/sim_arm.h"

#include <QCommandLineParser>
#include <QCoreApplication>
#include <QTimer>
#include <QUrl>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <functional>

namespace gw::app {
namespace {

void printEvent(const robot::ExecutionEvent& e) {
  nlohmann::json line = {{"event", robot::executionEventName(e.kind)}, {"message", e.message}};
  if (e.step >= 0) line["step"] = e.step + 1;
  if (!e.stepId.empty()) line["step_id"] = e.stepId;
  std::printf("%s\n", dumpLenient(line).c_str());
  std::fflush(stdout);
}

int exitCodeFor(robot::ExecutionEvent::Kind kind) {
  return kind == robot::ExecutionEvent::Kind::Finished ? 0 : 1;
}

// The plan checked against its approval by the approval unit, and what runs it.
struct Checked {
  plan::Plan plan;  // the bound plan
  robot::Approval approval;
  plan::Scene scene;
  std::shared_ptr<const robot::ArmModel> arm;
  robot::SimFaults faults;
  plan::VerifierSettings settings;  // with the executed prefix under --from-step
  int firstStep = 0;                 // --from-step N: N-1
};

// Read before the approval is checked (and so used up): a bad faults file uses nothing.
Result<robot::SimFaults> readFaults(const QCommandLineParser& p) {
  if (!p.isSet("faults")) return robot::SimFaults{};
  const std::string path = opt(p, "faults");
  auto text = readFile(path, 1 << 20);
  if (!text) return Error{text.error()};
  auto j = parseJsonBounded(*text, path);
  if (!j) return Error{j.error()};
  auto parsed = robot::simFaultsFromJson(*j);
  if (!parsed) return makeError(path + ": " + parsed.error());
  return parsed;
}

Result<Checked> checkInputs(const QCommandLineParser& p, const std::string& robotKind) {
  Checked c;
  auto faults = readFaults(p);
  if (!faults) return Error{faults.error()};
  c.faults = *faults;
  auto planned = readPlanFile(opt(p, "plan"));
  if (!planned) return Error{planned.error()};
  auto approval = robot::loadApproval(opt(p, "approval"));
  if (!approval) return makeError("no valid approval: " + approval.error());
  const std::string scenePath = p.isSet("scene") ? opt(p, "scene") : approval->scenePath;
  auto scene = robot::readBoundScene(scenePath);
  if (!scene) return makeError("refused: the approved scene cannot be read: " + scene.error());
  auto settings = readVerifierSettings(p, "settings");
  if (!settings) return Error{settings.error()};
  if (p.isSet("from-step")) {  // the same state as approve --from-step derived (commands/from_step.h)
    const auto n = integer(p, "from-step", 1, 200);
    if (!n) return Error{n.error()};
    settings = settingsFromStep(opt(p, "plan"), *planned, scene->scene, *n, *settings);
    if (!settings) return Error{settings.error()};
    c.firstStep = static_cast<int>(*n - 1);
  }
  auto armName = armBinding(p);
  if (!armName) return Error{armName.error()};
  auto arm = readArm(p);
  if (!arm) return Error{arm.error()};
  auto ledger = robot::ApprovalLedger::open(robot::defaultLedgerPath());
  if (!ledger) return makeError("refused: " + ledger.error());

  robot::ExecutionRequest request;
  request.plan = &*planned;
  request.approval = &*approval;
  request.scene = &*scene;
  request.settings = *settings;
  request.arm = *armName;
  request.operatorsDir = p.isSet("operators") ? opt(p, "operators") : configDir(p) + "/operators";
  request.allowUnsigned = p.isSet("allow-unsigned");
  request.requireSignature = p.isSet("require-signature");
  request.ledger = ledger->get();
  request.robot = robotKind;
  auto checked = robot::checkForExecution(request);
  if (!checked) return Error{checked.error()};
  c.plan = std::move(checked->plan);
  c.approval = std::move(checked->approval);
  c.scene = std::move(scene->scene);
  c.arm = *arm ? *arm : std::make_shared<robot::ArmModel>(robot::ArmModel::panda());
  c.settings = *settings;
  return c;
}

// --watch SCENE --watch-after-step K: SCENE is the newest view of the cell once K steps are done.
struct Watch {
  std::string path;
  int afterStep = -1;  // -1: no watch
};

// The newest view as a plan scene: a perceived scene.json as it is, or a scene input file (or any
// input the workbench opens) perceived here.
Result<plan::Scene> watchedScene(const std::string& path) {
  if (auto text = readFile(path, kMaxJsonBytes)) {
    const nlohmann::json j = parseJsonOrDiscarded(*text, path);
    if (j.is_object() && j.contains("objects") && j.contains("image_size")) return plan::loadScene(path);
  }
  auto input = document::openInput({path});
  if (!input) return makeError("--watch: " + input.error());
  const int last = input->source ? std::max(0, input->source->frameCount() - 1) : 0;  // a sequence's newest
  auto state = document::perceiveFrame(*input, last, perception::PerceptionOptions{});
  if (!state) return makeError("--watch: " + state.error());
  return (*state)->planScene();
}

// What a watch saw: set by its gate, printed with the stop that follows.
struct WatchOutcome {
  bool sceneChanged = false;
  std::string changeLine;  // the scene_changed event, printed right before the stop
};

// The gate asked before each step (the simulated arm and the rosbridge executor alike): before
// step K it reads the watched view and compares it with the approved scene; a change that matters
// stops the run before that step, with the reason.
std::function<std::string(int)> watchGate(const Checked& c, const Watch& watch, WatchOutcome& outcome) {
  return [&c, &watch, &outcome](int next) -> std::string {
    if (next != watch.afterStep) return "";
    auto now = watchedScene(watch.path);
    if (!now) {  // a view that cannot be read proves nothing safe: stop
      outcome.sceneChanged = true;
      return "the newest view of the cell cannot be read: " + now.error();
    }
    const plan::SceneChange change = plan::compareScenes(c.scene, *now, c.plan, static_cast<size_t>(next));
    for (const std::string& note : change.notes) std::fprintf(stderr, "watch: %s\n", note.c_str());
    if (!change.matters()) return "";
    nlohmann::json moved = nlohmann::json::array();
    for (const auto& m : change.moved) moved.push_back({{"name", m.name}, {"by_m", roundTo(m.byM, 4)}});
    nlohmann::json line = {{"event", "scene_changed"},
                           {"moved", moved},
                           {"gone", change.gone},
                           {"new_obstacles", change.newObstacles},
                           {"affected_steps", change.affectedSteps}};
    outcome.changeLine = dumpLenient(line);  // printed with the stop, after the events before it
    outcome.sceneChanged = true;
    std::string why = "the scene changed under the plan (";
    for (size_t k = 0; k < change.affectedSteps.size(); ++k) why += (k ? ", " : "step ") + change.affectedSteps[k];
    return why + (change.affectedSteps.empty() ? "" : " affected") + (change.newObstacles ? ", new obstacles" : "") + ")";
  };
}

// The exit status of a terminal event: 3 for a stop a watch caused.
int exitCodeAfterWatch(const robot::ExecutionEvent& e, const WatchOutcome& outcome) {
  return outcome.sceneChanged && e.kind == robot::ExecutionEvent::Kind::Stopped ? 3 : exitCodeFor(e.kind);
}

int runSimulated(const Checked& c, const robot::ExecutionAuthority& authority, const Watch& watch) {
  robot::SimulatedArm arm(c.arm, c.scene, c.faults);
  if (c.settings.prefix && c.settings.home) {  // --from-step: the arm stands where the first steps left it
    robot::ResumePoint resume;
    resume.firstStep = c.settings.prefix->skipSteps;
    resume.effector = *c.settings.home;
    resume.toolRotation = c.settings.prefix->toolRotation;
    resume.held = c.settings.prefix->held;
    resume.heldOffset = c.settings.prefix->heldOffset;
    if (auto st = arm.resumeAt(resume); !st) return fail(st.error());
  }
  WatchOutcome outcome;
  if (watch.afterStep >= 0) arm.setStepGate(watchGate(c, watch, outcome));
  (void)arm.start(c.plan, c.approval.id, authority);  // a refusal comes as an event
  constexpr double kTick = 0.02;                       // simulated seconds per advance
  for (int tick = 0; tick < 360000; ++tick)             // two simulated hours at most
    for (const auto& e : arm.advance(kTick)) {
      if (e.kind == robot::ExecutionEvent::Kind::Stopped && !outcome.changeLine.empty())
        std::printf("%s\n", outcome.changeLine.c_str());
      printEvent(e);
      if (robot::isTerminal(e.kind)) return exitCodeAfterWatch(e, outcome);
    }
  return fail("the simulated run did not end within two simulated hours");
}

int runRosbridge(const QCommandLineParser& p, const Checked& c, const robot::ExecutionAuthority& authority,
                 const Watch& watch) {
  const QUrl url(p.value("url"));
  if (!url.isValid() || (url.scheme() != "ws" && url.scheme() != "wss"))
    return usage("--url: expected ws://HOST:PORT, got '" + opt(p, "url") + "'");
  // QTimer takes int milliseconds: more than a day (1e7, inf) would overflow it.
  const auto timeout = number(p, "timeout", 0.001, 86400);
  if (!timeout) return usage(timeout.error());
  const double timeoutS = *timeout;
  int argc = 1;
  char name[] = "groundwork";
  char* argv[] = {name, nullptr};
  QCoreApplication app(argc, argv);
  rosbridge::RosbridgeClient client;
  rosbridge::RosbridgeExecutorSettings settings;
  if (p.isSet("topic")) settings.topics.plan = opt(p, "topic");
  rosbridge::RosbridgeExecutor executor(client, authority, settings);
  WatchOutcome outcome;
  if (watch.afterStep >= 0) executor.setStepGate(watchGate(c, watch, outcome));
  int code = 1;
  bool started = false;
  QObject::connect(&executor, &rosbridge::RosbridgeExecutor::progressed, &app,
                   [&](const robot::ExecutionEvent& e) {
                     if (e.kind == robot::ExecutionEvent::Kind::Stopped && !outcome.changeLine.empty())
                       std::printf("%s\n", outcome.changeLine.c_str());
                     printEvent(e);
                     if (robot::isTerminal(e.kind)) {
                       code = exitCodeAfterWatch(e, outcome);
                       app.quit();
                     }
                   });
  QObject::connect(&client, &rosbridge::RosbridgeClient::connected, &app, [&] {
    if (started) return;  // never resume after a reconnect
    started = true;
    rosbridge::RunStart start;  // --from-step N: steps N.. only, the robot told it resumes
    start.firstStep = c.firstStep;
    executor.execute(c.plan, c.approval.id, start);
  });
  QObject::connect(&client, &rosbridge::RosbridgeClient::statusLine, &app, [](const QString& line) {
    std::fprintf(stderr, "rosbridge: %s\n", line.toStdString().c_str());
  });
  QTimer::singleShot(static_cast<int>(std::ceil(timeoutS * 1000)), &app, [&] {
    std::fprintf(stderr, "groundwork: no end of execution within %s s; sending stop\n", formatGeneral(timeoutS).c_str());
    executor.stop();
    QTimer::singleShot(500, &app, [&] { app.quit(); });
  });
  client.connectTo(url);
  app.exec();
  client.disconnectFromServer();
  return code;
}

}  // namespace

int runExecute(int argc, char** argv) {
  QCommandLineParser p;
  p.addOptions({
      {"plan", "The approved plan (the same file 'groundwork approve' read).", "FILE"},
      {"approval", "The approval JSON written by 'groundwork approve'.", "FILE"},
      {"scene", "The scene (default: the one named in the approval).", "FILE"},
      {"robot", "sim (the simulated arm) or rosbridge.", "KIND"},
      {"url", "rosbridge server, ws://HOST:PORT (--robot rosbridge).", "URL", "ws://127.0.0.1:9090"},
      {"topic", "The topic the plan is published on (--robot rosbridge).", "NAME"},
      {"timeout", "Seconds before a rosbridge run is stopped (default 600).", "SECONDS", "600"},
      {"faults", "Faults to inject into the simulated arm (JSON: unreachable_step, "
                 "missed_grasp_step, stall_step).", "FILE"},
      {"watch", "The newest view of the cell (a perceived scene.json, or a scene file it perceives), "
                "taken after --watch-after-step steps: a change that matters to the rest of the plan "
                "stops the arm before its next step (exit 3): the simulated arm, or rosbridge (a stop is sent as "
                "step K is reported done).", "SCENE"},
      {"watch-after-step", "How many steps are done when the --watch view is taken.", "K"},
      {"from-step", "Run from step N: the first N-1 steps have run (a stopped run, or a re-plan's "
                    "executed prefix); the approval must be given with the same --from-step. The simulated arm "
                    "starts where they left it; rosbridge sends steps N.. only (the robot must be where "
                    "step N-1 left it).", "N"},
  });
  p.addOptions({
      {"require-signature", "Refuse an approval not signed by a trusted operator's key, even when no "
                            "operator's key is trusted yet."},
      {"allow-unsigned", "Run an unsigned approval although operators' keys exist (without keys an "
                         "unsigned approval runs anyway)."},
      {"operators", "Folder of trusted operators' public keys, NAME.pub (default CONFIG/operators).", "DIR"},
  });
  addVerifierOptions(p, "settings");
  addConfigDirOption(p);
  if (auto code = parseOrExit(p, argumentsOf(argc, argv),
                              "Runs an approved plan on the simulated arm or through rosbridge; "
                              "refuses a plan without a matching approval."))
    return *code;
  for (const char* required : {"plan", "approval", "robot"})
    if (!p.isSet(required)) return usage(std::string("--") + required + " is required");
  const std::string kind = opt(p, "robot");
  if (kind != "sim" && kind != "rosbridge")
    return usage("--robot: sim or rosbridge, not '" + kind + "'");
  if (kind == "rosbridge") {  // refused before the approval is used up
    if (auto timeout = number(p, "timeout", 0.001, 86400); !timeout)
      return usage(timeout.error());
  }
  Watch watch;
  if (p.isSet("watch") != p.isSet("watch-after-step")) return usage("--watch and --watch-after-step go together");
  if (p.isSet("watch")) {
    const auto k = integer(p, "watch-after-step", 0, 200);
    if (!k) return usage(k.error());
    watch.path = opt(p, "watch");
    watch.afterStep = static_cast<int>(*k);
  }
  if (p.isSet("from-step")) {
    const auto n = integer(p, "from-step", 1, 200);
    if (!n) return usage(n.error());
    if (watch.afterStep >= 0 && watch.afterStep < *n - 1)
      return usage("--watch-after-step " + std::to_string(watch.afterStep) + " comes before --from-step " +
                   std::to_string(*n) + " (the watch is taken once at least " + std::to_string(*n - 1) +
                   " steps are done)");
  }
  if (p.isSet("require-signature") && p.isSet("allow-unsigned"))
    return usage("--require-signature and --allow-unsigned exclude each other");
  auto checked = checkInputs(p, kind);  // the approval unit; it records the approval as used last
  if (!checked) return fail(checked.error());
  robot::ExecutionAuthority authority;
  authority.grant(checked->approval);
  std::fprintf(stderr, "executing approval %s (%s, %d steps) on %s\n", checked->approval.id.c_str(),
               checked->approval.operatorName.c_str(), checked->approval.steps,
               kind == "sim" ? "the simulated arm" : opt(p, "url").c_str());
  return kind == "sim" ? runSimulated(*checked, authority, watch)
                       : runRosbridge(p, *checked, authority, watch);
}

}  // namespace gw::app
