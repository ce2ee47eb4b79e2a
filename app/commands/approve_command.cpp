// `groundwork approve`: records an operator's approval of a plan for headless workflows. The plan
// must pass the verifier against the scene (with the arm's reach); the approval binds the plan's
// content hash, the scene file's hash (its frame) and the operator, under a random id.
#include "commands/cli.h"
#include "commands/commands.h"
#include "commands/plan_inputs.h"
#include "core/files.h"
#include "robot/approval.h"

#include <QCommandLineParser>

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
  });
  addVerifierOptions(p, "settings");
  if (auto code = parseOrExit(p, argumentsOf(argc, argv),
                              "Approves a plan that passes the verifier: binds its content hash, "
                              "the scene and the operator under an approval id."))
    return *code;
  for (const char* required : {"plan", "scene", "operator", "out"})
    if (!p.isSet(required)) return usage(std::string("--") + required + " is required");
  auto settings = readVerifierSettings(p, "settings");
  if (!settings) return fail(settings.error());
  const std::string scenePath = p.value("scene").toStdString();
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
  auto approval = robot::makeApproval(*planned, *sceneHash, scenePath,
                                      p.value("operator").toStdString());
  if (!approval) return fail("not approved: " + approval.error());
  const std::string text = robot::toJson(*approval).dump(2) + "\n";
  if (auto st = writeFile(p.value("out").toStdString(), text); !st) return fail(st.error());
  std::printf("approved %d step(s) as %s by %s -> %s\n", approval->steps, approval->id.c_str(),
              approval->operatorName.c_str(), p.value("out").toStdString().c_str());
  return 0;
}

}  // namespace gw::app
