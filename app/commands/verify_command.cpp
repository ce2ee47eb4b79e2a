// `groundwork verify`: runs the deterministic verifier on one plan against one scene and prints
// its findings, executability and task success as JSON. Findings are not failures: exit 0.
#include "commands/cli.h"
#include "commands/commands.h"
#include "core/files.h"
#include "plan/verifier.h"

#include <QCommandLineParser>

#include <cstdio>

namespace gw::app {

namespace {

// A plan file is the VLM's answer itself, the output of `groundwork ask` ({"parsed": ...}) or a
// session.json of `groundwork plan` ({"final_plan": ...}).
Result<plan::Plan> readPlanFile(const std::string& path) {
  auto text = readFile(path, 64ull * 1024 * 1024);
  if (!text) return Error{text.error()};
  nlohmann::json j = nlohmann::json::parse(*text, nullptr, false);
  if (j.is_discarded()) return makeError(path + ": not valid JSON");
  if (j.is_object() && !j.contains("task_steps"))
    for (const char* key : {"parsed", "final_plan"})
      if (j.contains(key) && j[key].is_object()) return plan::planFromJson(j[key], path + ": " + key);
  return plan::planFromJson(j, path);
}

Result<plan::VerifierSettings> readSettings(const QCommandLineParser& p) {
  plan::VerifierSettings settings;
  if (p.isSet("settings")) {
    const std::string path = p.value("settings").toStdString();
    auto text = readFile(path, 1024 * 1024);
    if (!text) return Error{text.error()};
    nlohmann::json j = nlohmann::json::parse(*text, nullptr, false);
    if (j.is_discarded()) return makeError(path + ": not valid JSON");
    auto parsed = plan::verifierSettingsFromJson(j);
    if (!parsed) return makeError(path + ": " + parsed.error());
    settings = *parsed;
  }
  if (p.isSet("home")) {
    const QStringList parts = p.value("home").split(',');
    bool ok = parts.size() == 3;
    Eigen::Vector3d home;
    for (int i = 0; ok && i < 3; ++i) home[i] = parts[i].trimmed().toDouble(&ok);
    if (!ok) return makeError("--home: expected x,y,z in metres, got '" + p.value("home").toStdString() + "'");
    settings.home = home;
  }
  return settings;
}

}  // namespace

int runVerify(int argc, char** argv) {
  QCommandLineParser p;
  p.addOptions({
      {"plan", "The plan: JSON in the VLM output format (task_steps with step_id and action), "
               "the output of 'groundwork ask' or a session.json of 'groundwork plan'.", "FILE"},
      {"scene", "The scene.json that 'groundwork perceive' wrote.", "FILE"},
      {"task", "The task text; its goal decides task_success.", "TEXT"},
      {"settings", "Verifier settings JSON (safe_zone, max_force, fragile_force, "
                   "obstacle_clearance, ...).", "FILE"},
      {"home", "Effector position before the first step, x,y,z in metres.", "X,Y,Z"},
      {"out", "Also write the report to this file.", "FILE"},
  });
  if (auto code = parseOrExit(p, argumentsOf(argc, argv),
                              "Checks a plan against a scene: parameter, logic and constraint "
                              "findings, executability and task success."))
    return *code;
  if (!p.isSet("plan")) return usage("--plan is required");
  if (!p.isSet("scene")) return usage("--scene is required");
  auto settings = readSettings(p);
  if (!settings) return fail(settings.error());
  auto scene = plan::loadScene(p.value("scene").toStdString());
  if (!scene) return fail(scene.error());
  auto planned = readPlanFile(p.value("plan").toStdString());
  if (!planned) return fail(planned.error());
  const plan::Verification v =
      plan::verifyPlan(*planned, *scene, p.value("task").toStdString(), *settings);
  nlohmann::json report = plan::toJson(v);
  if (!planned->notes.empty()) report["notes"] = planned->notes;
  const std::string text = report.dump(2) + "\n";
  if (p.isSet("out"))
    if (auto st = writeFile(p.value("out").toStdString(), text); !st) return fail(st.error());
  std::fwrite(text.data(), 1, text.size(), stdout);
  return 0;
}

}  // namespace gw::app
