// `groundwork approve`: records an operator's approval of a plan for headless workflows. The plan
// must pass the verifier against the scene (with the arm's reach); the approval binds the plan as
// written and as parsed (canonical texts, named targets resolved to coordinates), the scene
// file's hash (its frame), the verifier settings, the arm and the operator, under a random id,
// until it expires; with the operator's key it is signed.
#include "commands/approval_inputs.h"
#include "commands/cli.h"
#include "commands/commands.h"
#include "commands/plan_inputs.h"
#include "core/files.h"
#include "core/json_limits.h"
#include "robot/approval.h"
#include "robot/bound_plan.h"
#include "robot/operator_keys.h"

#include <QCommandLineParser>
#include <QFile>

#include <cmath>
#include <cstdio>

namespace gw::app {

int runApprove(int argc, char** argv) {
  QCommandLineParser p;
  p.addOptions({
      {"plan", "The plan (VLM output JSON, 'groundwork ask' output or a session.json).", "FILE"},
      {"scene", "The scene.json the plan was made for.", "FILE"},
      {"task", "The task text; when given, its goal must be reached.", "TEXT"},
      {"operator", "Who approves (recorded with the approval).", "NAME"},
      {"out", "Where to write the approval JSON.", "FILE"},
      {"valid-for", "Seconds the approval stays valid (default 600).", "SECONDS", "600"},
      {"sign", "Sign with the operator's key (CONFIG/operator/ed25519.pem); refuses without one. "
               "Without --sign the approval is signed when that key exists."},
      {"no-sign", "Do not sign even when a key exists."},
  });
  addVerifierOptions(p, "settings");
  addConfigDirOption(p);
  if (auto code = parseOrExit(p, argumentsOf(argc, argv),
                              "Approves a plan that passes the verifier: binds its content hash, "
                              "the scene and the operator under an approval id."))
    return *code;
  for (const char* required : {"plan", "scene", "operator", "out"})
    if (!p.isSet(required)) return usage(std::string("--") + required + " is required");
  auto settings = readVerifierSettings(p, "settings");
  if (!settings) return fail(settings.error());
  const std::string scenePath = p.value("scene").toStdString();
  // The approval binds the scene file's hash, which execute checks again: it must be a file.
  if (isSceneDescription(scenePath)) return fail(sceneDescriptionRefusal(scenePath));
  auto scene = plan::loadScene(scenePath);
  if (!scene) return fail(scene.error());
  auto sceneHash = robot::fileSha256(scenePath);
  if (!sceneHash) return fail(sceneHash.error());
  auto planned = readPlanFile(p.value("plan").toStdString());
  if (!planned) return fail(planned.error());

  const plan::Verification v =
      plan::verifyPlan(*planned, *scene, p.value("task").toStdString(), *settings);
  if (!v.clean()) {
    std::fprintf(stderr, "groundwork: not approved: the verifier reports %zu finding(s):\n",
                 v.findings.size());
    for (const auto& f : v.findings)
      std::fprintf(stderr, "  %s%s: %s\n", f.stepId.empty() ? "plan" : ("step " + f.stepId).c_str(),
                   f.kind.empty() ? "" : (" [" + f.kind + "]").c_str(), f.message.c_str());
    return 1;
  }
  const auto validForOption = numberOption(p.value("valid-for").toStdString(), "valid-for", 1, 7 * 24 * 3600);
  if (!validForOption) return usage(validForOption.error());
  const double validFor = *validForOption;
  if (validFor != std::floor(validFor))  // an approval expires on a whole second: 1.9 is not cut to 1
    return usage("--valid-for takes whole seconds, not " + p.value("valid-for").toStdString());
  auto arm = armBinding(p);
  if (!arm) return fail(arm.error());
  robot::ApprovalBinding binding;
  binding.scene = &*scene;
  binding.settingsSha256 = settingsBinding(*settings);
  binding.arm = *arm;
  binding.validForS = static_cast<int>(validFor);
  auto approval = robot::makeBoundApproval(*planned, *sceneHash, scenePath,
                                           p.value("operator").toStdString(), binding);
  if (!approval) return fail("not approved: " + approval.error());
  // What is sent is the bound plan (named targets as coordinates): it must pass on its own.
  auto bound = robot::bindSteps(*planned, *scene);
  if (!bound) return fail("not approved: " + bound.error());
  const plan::Verification boundCheck =
      plan::verifyPlan(robot::boundPlan(*planned, *bound), *scene, p.value("task").toStdString(), *settings);
  if (!boundCheck.clean())
    return fail("not approved: with its targets resolved to coordinates the verifier reports: " +
                boundCheck.findings.front().message);
  const std::string keyPath = robot::operatorKeyFiles(configDir(p), "").privateKey;
  const bool haveKey = QFile::exists(QString::fromStdString(keyPath));
  if (p.isSet("sign") || (haveKey && !p.isSet("no-sign"))) {
    auto sig = robot::signMessage(keyPath, robot::approvalSigningText(*approval));
    if (!sig) return fail("not approved: " + sig.error());
    approval->signatureKey = sig->publicKeyHex;
    approval->signature = sig->valueHex;
  }
  const std::string text = dumpLenient(robot::toJson(*approval), 2) + "\n";
  if (auto st = writeFile(p.value("out").toStdString(), text); !st) return fail(st.error());
  std::printf("approved %d step(s) as %s by %s%s, valid until %s -> %s\n", approval->steps,
              approval->id.c_str(), approval->operatorName.c_str(),
              approval->signature.empty() ? "" : " (signed)", approval->expiresAt.c_str(),
              p.value("out").toStdString().c_str());
  return 0;
}

}  // namespace gw::app
