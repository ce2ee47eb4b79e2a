// `groundwork verify`: runs the deterministic verifier on one plan against one scene and prints
// its findings, executability and task success as JSON. Findings are not failures: exit 0.
#include "commands/cli.h"
#include "core/json_limits.h"
#include "commands/commands.h"
#include "commands/plan_inputs.h"
#include "core/files.h"
#include "plan/verifier.h"

#include <QCommandLineParser>
#include <QTemporaryDir>

#include <cstdio>

namespace gw::app {

int runVerify(int argc, char** argv) {
  QCommandLineParser p;
  p.addOptions({
      {"plan", "The plan: JSON in the VLM output format (task_steps with step_id and action), "
               "the output of 'groundwork ask' or a session.json of 'groundwork plan'.", "FILE"},
      {"scene", "The scene.json that 'groundwork perceive' wrote, or a scene description "
                "(perceived first).", "FILE"},
      {"task", "The task text; its goal decides task_success.", "TEXT"},
      {"out", "Also write the report to this file.", "FILE"},
  });
  addVerifierOptions(p, "settings");
  addSceneSegmenterOption(p);
  if (auto code = parseOrExit(p, argumentsOf(argc, argv),
                              "Checks a plan against a scene: parameter, logic and constraint "
                              "findings, executability and task success."))
    return *code;
  if (!p.isSet("plan")) return usage("--plan is required");
  if (!p.isSet("scene")) return usage("--scene is required");
  auto settings = readVerifierSettings(p, "settings");
  if (!settings) return fail(settings.error());
  QTemporaryDir perceived;
  auto planScene = resolvePlanScene(opt(p, "scene"), perceived.path().toStdString(),
                                    opt(p, "segmenter"));
  if (!planScene) return fail(planScene.error());
  auto scene = plan::loadScene(planScene->scenePath);
  if (!scene) return fail(scene.error());
  auto planned = readPlanFile(opt(p, "plan"));
  if (!planned) return fail(planned.error());
  const plan::Verification v =
      plan::verifyPlan(*planned, *scene, opt(p, "task"), *settings);
  nlohmann::json report = plan::toJson(v);
  if (!planned->notes.empty()) report["notes"] = planned->notes;
  const std::string text = dumpLenient(report, 2) + "\n";
  if (p.isSet("out"))
    if (auto st = writeFile(opt(p, "out"), text); !st) return fail(st.error());
  std::fwrite(text.data(), 1, text.size(), stdout);
  return 0;
}

}  // namespace gw::app
