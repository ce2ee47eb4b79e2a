// `groundwork approve`: records an operator's approval of a plan for headless workflows, through
// the approval unit (robot/approval_unit.h), as the workbench's Send does. The plan must pass the
// verifier against the scene (with the arm's reach); the approval binds the plan as written and
// as parsed (canonical texts, named targets resolved to coordinates), the scene file's hash (its
// frame) and its obstacle cloud's, the verifier settings, the arm and the operator, under a
// random id, until it expires; with the operator's key (which must be that operator's) it is
// signed. --from-step N approves a plan whose first N-1 steps have run (commands/from_step.h).
#include "commands/approval_inputs.h"
#include "commands/cli.h"
#include "commands/commands.h"
#include "commands/from_step.h"
#include "commands/plan_inputs.h"
#include "core/files.h"
#include "core/json_limits.h"
#include "robot/approval_unit.h"

#include <QCommandLineParser>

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
      {"valid-for", "Whole seconds the approval stays valid (default 600).", "SECONDS", "600"},
      {"sign", "Sign with the operator's key (CONFIG/operator/ed25519.pem); refuses without one. "
               "Without --sign the approval is signed when that key exists."},
      {"no-sign", "Do not sign even when a key exists."},
      {"from-step", "The plan's first N-1 steps have run (a re-plan's executed prefix): the verifier "
                    "judges steps N.. from the state they left; execute with the same --from-step.", "N"},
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
  const std::string scenePath = opt(p, "scene");
  // The approval binds the scene file's hash, which execute checks again: it must be a file.
  if (isSceneDescription(scenePath)) return fail(sceneDescriptionRefusal(scenePath));
  auto scene = robot::readBoundScene(scenePath);  // read once: the bytes hashed are the bytes parsed
  if (!scene) return fail(scene.error());
  auto planned = readPlanFile(opt(p, "plan"));
  if (!planned) return fail(planned.error());
  const auto validFor = number(p, "valid-for", 1, 7 * 24 * 3600);
  if (!validFor) return usage(validFor.error());
  if (*validFor != static_cast<double>(static_cast<int>(*validFor)))
    return usage("--valid-for takes whole seconds, not " + opt(p, "valid-for"));
  if (p.isSet("sign") && p.isSet("no-sign")) return usage("--sign and --no-sign exclude each other");
  auto arm = armBinding(p);
  if (!arm) return fail(arm.error());
  if (p.isSet("from-step")) {
    const auto n = integer(p, "from-step", 1, 200);
    if (!n) return usage(n.error());
    auto from = settingsFromStep(opt(p, "plan"), *planned, scene->scene, *n, *settings);
    if (!from) return fail(from.error());
    settings = std::move(from);
  }
  robot::ApprovalRequest request;
  request.plan = &*planned;
  request.scene = &*scene;
  request.task = opt(p, "task");
  request.settings = *settings;
  request.arm = *arm;
  request.operatorName = opt(p, "operator");
  request.validForS = static_cast<int>(*validFor);
  request.configDir = configDir(p);
  request.signing = p.isSet("sign")      ? robot::Signing::Required
                    : p.isSet("no-sign") ? robot::Signing::Never
                                         : robot::Signing::IfKeyExists;
  auto approval = robot::approvePlan(request);
  if (!approval) return fail(approval.error());
  const std::string text = dumpLenient(robot::toJson(*approval), 2) + "\n";
  if (auto st = writeFile(opt(p, "out"), text); !st) return fail(st.error());
  std::printf("approved %d step(s) as %s by %s%s, valid until %s -> %s\n", approval->steps,
              approval->id.c_str(), approval->operatorName.c_str(),
              approval->signature.empty() ? "" : " (signed)", approval->expiresAt.c_str(),
              opt(p, "out").c_str());
  return 0;
}

}  // namespace gw::app
