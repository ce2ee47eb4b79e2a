// `groundwork execute`: runs an approved plan on the simulated arm or on a robot behind rosbridge
// and prints one JSON line per execution event. Nothing is sent unless the approval matches the
// plan byte for byte (content hash), the scene file is the one approved, and the verifier still
// passes the plan; every refusal names its reason and exits 1.
#include "commands/cli.h"
#include "commands/commands.h"
#include "commands/plan_inputs.h"
#include "core/files.h"
#include "link/rosbridge_client.h"
#include "link/rosbridge_executor.h"
#include "robot/approval.h"
#include "robot/sim_arm.h"

#include <QCommandLineParser>
#include <QCoreApplication>
#include <QTimer>
#include <QUrl>

#include <cstdio>

namespace gw::app {
namespace {

void printEvent(const robot::ExecutionEvent& e) {
  nlohmann::json line = {{"event", robot::executionEventName(e.kind)}, {"message", e.message}};
  if (e.step >= 0) line["step"] = e.step + 1;
  if (!e.stepId.empty()) line["step_id"] = e.stepId;
  std::printf("%s\n", line.dump().c_str());
  std::fflush(stdout);
}

int exitCodeFor(robot::ExecutionEvent::Kind kind) {
  return kind == robot::ExecutionEvent::Kind::Finished ? 0 : 1;
}

// The plan, its approval and the scene, each checked against the others; an error says why the
// plan must not run.
struct Checked {
  plan::Plan plan;
  robot::Approval approval;
  plan::Scene scene;
  std::shared_ptr<const robot::ArmModel> arm;
};

Result<Checked> checkInputs(const QCommandLineParser& p) {
  Checked c;
  auto planned = readPlanFile(p.value("plan").toStdString());
  if (!planned) return Error{planned.error()};
  c.plan = std::move(planned.value());
  auto approval = robot::loadApproval(p.value("approval").toStdString());
  if (!approval) return makeError("no valid approval: " + approval.error());
  c.approval = *approval;
  if (const std::string why = robot::approvalMismatch(c.plan, c.approval); !why.empty())
    return makeError("refused: " + why + "; approve the plan again");
  const std::string scenePath =
      p.isSet("scene") ? p.value("scene").toStdString() : c.approval.scenePath;
  auto sceneHash = robot::fileSha256(scenePath);
  if (!sceneHash) return makeError("refused: the approved scene cannot be read: " + sceneHash.error());
  if (*sceneHash != c.approval.sceneSha256)
    return makeError("refused: " + scenePath + " is not the scene (frame) approval " +
                     c.approval.id + " was given for");
  auto scene = plan::loadScene(scenePath);
  if (!scene) return Error{scene.error()};
  c.scene = std::move(scene.value());
  auto settings = readVerifierSettings(p, "settings");
  if (!settings) return Error{settings.error()};
  const plan::Verification v = plan::verifyPlan(c.plan, c.scene, "", *settings);
  if (!v.clean())
    return makeError("refused: the verifier now reports " + std::to_string(v.findings.size()) +
                     " finding(s), the first: " + v.findings.front().message);
  auto arm = readArm(p);
  if (!arm) return Error{arm.error()};
  c.arm = *arm ? *arm : std::make_shared<robot::ArmModel>(robot::ArmModel::panda());
  return c;
}

int runSimulated(const QCommandLineParser& p, const Checked& c,
                 const robot::ExecutionAuthority& authority) {
  robot::SimFaults faults;
  if (p.isSet("faults")) {
    auto text = readFile(p.value("faults").toStdString(), 1 << 20);
    if (!text) return fail(text.error());
    const auto j = nlohmann::json::parse(*text, nullptr, false);
    if (j.is_discarded()) return fail(p.value("faults").toStdString() + ": not valid JSON");
    auto parsed = robot::simFaultsFromJson(j);
    if (!parsed) return fail(p.value("faults").toStdString() + ": " + parsed.error());
    faults = *parsed;
  }
  robot::SimulatedArm arm(c.arm, c.scene, faults);
  (void)arm.start(c.plan, c.approval.id, authority);  // a refusal comes as an event
  constexpr double kTick = 0.02;                       // simulated seconds per advance
  for (int tick = 0; tick < 360000; ++tick)             // two simulated hours at most
    for (const auto& e : arm.advance(kTick)) {
      printEvent(e);
      if (robot::isTerminal(e.kind)) return exitCodeFor(e.kind);
    }
  return fail("the simulated run did not end within two simulated hours");
}

int runRosbridge(const QCommandLineParser& p, const Checked& c,
                 const robot::ExecutionAuthority& authority) {
  const QUrl url(p.value("url"));
  if (!url.isValid() || (url.scheme() != "ws" && url.scheme() != "wss"))
    return usage("--url: expected ws://HOST:PORT, got '" + p.value("url").toStdString() + "'");
  bool ok = false;
  const double timeoutS = p.value("timeout").toDouble(&ok);
  if (!ok || timeoutS <= 0) return usage("--timeout: seconds, a positive number");
  int argc = 1;
  char name[] = "groundwork";
  char* argv[] = {name, nullptr};
  QCoreApplication app(argc, argv);
  link::RosbridgeClient client;
  link::RosbridgeExecutorSettings settings;
  if (p.isSet("topic")) settings.topics.plan = p.value("topic").toStdString();
  link::RosbridgeExecutor executor(client, authority, settings);
  int code = 1;
  bool started = false;
  QObject::connect(&executor, &link::RosbridgeExecutor::event, &app,
                   [&](const robot::ExecutionEvent& e) {
                     printEvent(e);
                     if (robot::isTerminal(e.kind)) {
                       code = exitCodeFor(e.kind);
                       app.quit();
                     }
                   });
  QObject::connect(&client, &link::RosbridgeClient::connected, &app, [&] {
    if (started) return;  // never resume after a reconnect
    started = true;
    executor.execute(c.plan, c.approval.id);
  });
  QObject::connect(&client, &link::RosbridgeClient::statusLine, &app, [](const QString& line) {
    std::fprintf(stderr, "rosbridge: %s\n", line.toStdString().c_str());
  });
  QTimer::singleShot(static_cast<int>(timeoutS * 1000), &app, [&] {
    std::fprintf(stderr, "groundwork: no end of execution within %g s; sending stop\n", timeoutS);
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
  });
  addVerifierOptions(p, "settings");
  if (auto code = parseOrExit(p, argumentsOf(argc, argv),
                              "Runs an approved plan on the simulated arm or through rosbridge; "
                              "refuses a plan without a matching approval."))
    return *code;
  for (const char* required : {"plan", "approval", "robot"})
    if (!p.isSet(required)) return usage(std::string("--") + required + " is required");
  const std::string kind = p.value("robot").toStdString();
  if (kind != "sim" && kind != "rosbridge")
    return usage("--robot: sim or rosbridge, not '" + kind + "'");
  auto checked = checkInputs(p);
  if (!checked) return fail(checked.error());
  robot::ExecutionAuthority authority;
  authority.grant(checked->approval);
  std::fprintf(stderr, "executing approval %s (%s, %d steps) on %s\n", checked->approval.id.c_str(),
               checked->approval.operatorName.c_str(), checked->approval.steps,
               kind == "sim" ? "the simulated arm" : p.value("url").toStdString().c_str());
  return kind == "sim" ? runSimulated(p, *checked, authority)
                       : runRosbridge(p, *checked, authority);
}

}  // namespace gw::app
