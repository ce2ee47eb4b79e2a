// `groundwork execute`: runs an approved plan on the simulated arm or on a robot behind rosbridge
// and prints one JSON line per execution event. Nothing is sent unless the approval matches the
// plan as written (content hash) and as parsed (canonical texts, resolved targets), the scene file
// is the one approved, the verifier settings and the arm are the approved ones, the approval has
// not expired nor been used before (the archive records it), its signature holds (required with
// --require-signature), and the verifier still passes the plan; every refusal names its reason
// and exits 1. What runs and is sent is the bound plan: canonical texts, coordinates for names.
#include "archive/archive.h"
#include "core/json_limits.h"
#include "commands/approval_inputs.h"
#include "commands/cli.h"
#include "core/numbers.h"
#include "commands/commands.h"
#include "commands/plan_inputs.h"
#include "core/files.h"
#include "rosbridge/rosbridge_client.h"
#include "rosbridge/rosbridge_executor.h"
#include "robot/approval.h"
#include "robot/bound_plan.h"
#include "robot/operator_keys.h"
#include "robot/sim_arm.h"

#include <QCommandLineParser>
#include <QCoreApplication>
#include <QTimer>
#include <QUrl>

#include <cmath>
#include <cstdio>
#include <ctime>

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

// The plan, its approval and the scene, each checked against the others; an error says why the
// plan must not run.
struct Checked {
  plan::Plan plan;
  robot::Approval approval;
  plan::Scene scene;
  std::shared_ptr<const robot::ArmModel> arm;
};

std::string firstStepDifference(const nlohmann::json& approved, const nlohmann::json& now) {
  for (std::size_t i = 0; i < approved.size() || i < now.size(); ++i) {
    const nlohmann::json a = i < approved.size() ? approved[i] : nlohmann::json();
    const nlohmann::json b = i < now.size() ? now[i] : nlohmann::json();
    if (a == b) continue;
    auto text = [](const nlohmann::json& s) {
      return s.is_object() && s.contains("canonical") && s["canonical"].is_string()
                 ? s["canonical"].get<std::string>()
                 : std::string("(no step)");
    };
    return "step " + std::to_string(i + 1) + ": approved '" + text(a) + "', now '" + text(b) + "'";
  }
  return "the steps are the same";
}

Status checkSignature(const QCommandLineParser& p, const robot::Approval& a) {
  const bool required = p.isSet("require-signature");
  if (a.signature.empty())
    return required ? makeError("refused: approval " + a.id + " is not signed and --require-signature is set")
                    : Status{};
  const robot::Signature sig{a.signatureKey, a.signature};
  if (!robot::verifySignature(sig, robot::approvalSigningText(a)))
    return makeError("refused: the signature of approval " + a.id +
                     " does not match its contents (forged or edited after signing)");
  if (!required) return {};
  const std::string dir = p.isSet("operators") ? p.value("operators").toStdString()
                                               : configDir(p) + "/operators";
  for (const auto& key : robot::trustedKeys(dir))
    if (key.publicKeyHex == a.signatureKey) return {};
  return makeError("refused: approval " + a.id + " is signed by a key that is not among the trusted operators' keys in " +
                   dir);
}

Result<Checked> checkInputs(const QCommandLineParser& p) {
  Checked c;
  auto planned = readPlanFile(p.value("plan").toStdString());
  if (!planned) return Error{planned.error()};
  auto approval = robot::loadApproval(p.value("approval").toStdString());
  if (!approval) return makeError("no valid approval: " + approval.error());
  c.approval = *approval;
  const robot::Approval& a = c.approval;
  if (a.version < 2)
    return makeError("refused: approval " + a.id + " does not bind the parsed plan, settings and arm "
                     "(an older format); approve the plan again");
  if (auto st = checkSignature(p, a); !st) return Error{st.error()};
  if (const std::string why = robot::approvalExpired(a, static_cast<double>(std::time(nullptr))); !why.empty())
    return makeError("refused: " + why + "; approve the plan again");
  if (robot::planContentHash(*planned) != a.sourceSha256 || int(planned->steps.size()) != a.steps)
    return makeError("refused: the plan changed after approval " + a.id + " was given (by " + a.operatorName +
                     " at " + a.approvedAt + "); approve the plan again");
  const std::string scenePath = p.isSet("scene") ? p.value("scene").toStdString() : a.scenePath;
  auto sceneHash = robot::fileSha256(scenePath);
  if (!sceneHash) return makeError("refused: the approved scene cannot be read: " + sceneHash.error());
  if (*sceneHash != a.sceneSha256)
    return makeError("refused: " + scenePath + " is not the scene (frame) approval " + a.id + " was given for");
  auto scene = plan::loadScene(scenePath);
  if (!scene) return Error{scene.error()};
  c.scene = std::move(scene.value());
  auto bound = robot::bindSteps(*planned, c.scene);
  if (!bound) return makeError("refused: " + bound.error());
  if (robot::toJson(*bound) != a.boundSteps)
    return makeError("refused: the plan reads differently now than when approval " + a.id + " was given (" +
                     firstStepDifference(a.boundSteps, robot::toJson(*bound)) + ")");
  c.plan = robot::boundPlan(*planned, *bound);
  if (const std::string why = robot::approvalMismatch(c.plan, a); !why.empty())
    return makeError("refused: " + why + "; approve the plan again");
  auto settings = readVerifierSettings(p, "settings");
  if (!settings) return Error{settings.error()};
  if (settingsBinding(*settings) != a.settingsSha256)
    return makeError("refused: the verifier settings (--settings, --home) differ from those approval " + a.id +
                     " was given under");
  auto armName = armBinding(p);
  if (!armName) return Error{armName.error()};
  if (*armName != a.arm)
    return makeError("refused: the arm '" + *armName + "' is not the arm approval " + a.id + " was given for ('" +
                     a.arm + "')");
  const plan::Verification v = plan::verifyPlan(c.plan, c.scene, "", *settings);
  if (!v.clean())
    return makeError("refused: the verifier now reports " + std::to_string(v.findings.size()) +
                     " finding(s), the first: " + v.findings.front().message);
  auto arm = readArm(p);
  if (!arm) return Error{arm.error()};
  c.arm = *arm ? *arm : std::make_shared<robot::ArmModel>(robot::ArmModel::panda());
  return c;
}

// Records the approval as consumed; a second execute of the same approval is refused here.
Status consumeOnce(const QCommandLineParser& p, const Checked& c, const std::string& robotKind) {
  const std::string path =
      p.isSet("archive") ? p.value("archive").toStdString() : archive::defaultArchivePath();
  auto store = archive::Archive::open(path);
  if (!store) return makeError("refused: the archive that records used approvals cannot be opened: " + store.error());
  if (auto st = (*store)->consumeApproval(c.approval.id, c.approval.planSha256, c.approval.operatorName, robotKind);
      !st)
    return makeError("refused: " + st.error());
  return {};
}

int runSimulated(const QCommandLineParser& p, const Checked& c,
                 const robot::ExecutionAuthority& authority) {
  robot::SimFaults faults;
  if (p.isSet("faults")) {
    auto text = readFile(p.value("faults").toStdString(), 1 << 20);
    if (!text) return fail(text.error());
    const auto j = parseJsonOrDiscarded(*text, p.value("faults").toStdString());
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
  // QTimer takes int milliseconds: more than a day (1e7, inf) would overflow it.
  const auto timeout = numberOption(p.value("timeout").toStdString(), "timeout", 0.001, 86400);
  if (!timeout) return usage(timeout.error());
  const double timeoutS = *timeout;
  int argc = 1;
  char name[] = "groundwork";
  char* argv[] = {name, nullptr};
  QCoreApplication app(argc, argv);
  rosbridge::RosbridgeClient client;
  rosbridge::RosbridgeExecutorSettings settings;
  if (p.isSet("topic")) settings.topics.plan = p.value("topic").toStdString();
  rosbridge::RosbridgeExecutor executor(client, authority, settings);
  int code = 1;
  bool started = false;
  QObject::connect(&executor, &rosbridge::RosbridgeExecutor::progressed, &app,
                   [&](const robot::ExecutionEvent& e) {
                     printEvent(e);
                     if (robot::isTerminal(e.kind)) {
                       code = exitCodeFor(e.kind);
                       app.quit();
                     }
                   });
  QObject::connect(&client, &rosbridge::RosbridgeClient::connected, &app, [&] {
    if (started) return;  // never resume after a reconnect
    started = true;
    executor.execute(c.plan, c.approval.id);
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
  });
  p.addOptions({
      {"archive", "The archive that records used approvals (default: the plan archive).", "FILE"},
      {"require-signature", "Refuse an approval not signed by a trusted operator's key."},
      {"operators", "Folder of trusted operators' public keys (default CONFIG/operators).", "DIR"},
  });
  addVerifierOptions(p, "settings");
  addConfigDirOption(p);
  if (auto code = parseOrExit(p, argumentsOf(argc, argv),
                              "Runs an approved plan on the simulated arm or through rosbridge; "
                              "refuses a plan without a matching approval."))
    return *code;
  for (const char* required : {"plan", "approval", "robot"})
    if (!p.isSet(required)) return usage(std::string("--") + required + " is required");
  const std::string kind = p.value("robot").toStdString();
  if (kind != "sim" && kind != "rosbridge")
    return usage("--robot: sim or rosbridge, not '" + kind + "'");
  if (kind == "rosbridge") {  // refused before the approval is used up
    if (auto timeout = numberOption(p.value("timeout").toStdString(), "timeout", 0.001, 86400); !timeout)
      return usage(timeout.error());
  }
  auto checked = checkInputs(p);
  if (!checked) return fail(checked.error());
  if (auto st = consumeOnce(p, *checked, kind); !st) return fail(st.error());
  robot::ExecutionAuthority authority;
  authority.grant(checked->approval);
  std::fprintf(stderr, "executing approval %s (%s, %d steps) on %s\n", checked->approval.id.c_str(),
               checked->approval.operatorName.c_str(), checked->approval.steps,
               kind == "sim" ? "the simulated arm" : p.value("url").toStdString().c_str());
  return kind == "sim" ? runSimulated(p, *checked, authority)
                       : runRosbridge(p, *checked, authority);
}

}  // namespace gw::app
