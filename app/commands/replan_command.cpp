// `groundwork replan`: after K steps of a planned session have run and the cell has changed, runs
// the supervision loop for the remaining steps on the new scene with the state the executed
// prefix left (loop/replan.h: where the effector is, what the gripper holds), and writes
// DIR2/plan.json (the whole plan: the executed prefix unchanged, then the new steps, with the
// prefix's state as "executed_prefix"), DIR2/diff.json (unchanged, changed, added, removed) and
// DIR2/session.json (the loop's rounds for the remaining steps). Execution goes on with
// `approve --from-step K+1` and `execute --from-step K+1` (commands/from_step.h).
#include "archive/archive.h"
#include "commands/backend_options.h"
#include "commands/cli.h"
#include "commands/commands.h"
#include "commands/from_step.h"
#include "commands/plan_inputs.h"
#include "core/files.h"
#include "core/json_geometry.h"
#include "core/json_limits.h"
#include "document/loop_job.h"
#include "loop/executed_prefix.h"
#include "loop/replan.h"
#include "prompts/prompt_builder.h"

#include <QCommandLineParser>

#include <cstdio>
#include <filesystem>
#include <optional>

namespace gw::app {

namespace {

ModelOptions replanVlmOptions() {
  ModelOptions m;
  m.role = "the VLM";
  m.kinds = "The VLM: offline (default), openai, ollama or replay.";
  m.defaultKind = "offline";
  return m;
}

void addReplanOptions(QCommandLineParser& p) {
  p.addOptions({
      {"session", "The planned session: DIR/session.json of 'groundwork plan' (its task, its final plan "
                  "and the scene it was planned on).", "DIR"},
      {"scene", "The newer view of the cell: a perceived scene.json, or a scene description (perceived "
                "first into OUT/perceived).", "FILE"},
      {"after-step", "How many steps of the plan have run (K: 0 to the number of steps less one).", "K"},
      {"image", "The new view's annotated image (PNG or JPEG) sent to the VLM.", "FILE"},
      {"strategy", QString::fromStdString("Prompt strategy: " + prompts::vlmStrategyList() + " (default direct)."), "NAME", "direct"},
      {"max-iters", "N_max, the rounds before the fallback (default 5).", "N", "5"},
      {"tau", "Accept only above this confidence (default 0.8).", "T", "0.8"},
      {"no-fallback", "At N_max hand over to the operator without the fallback round."},
      {"archive", "The session archive (default: " + QString::fromStdString(archive::defaultArchivePath()) + ").", "FILE"},
      {"no-archive", "Do not archive this session."},
      {"prompts", "Folder whose templates override the built-in prompts/.", "DIR"},
      {"out", "Output folder for plan.json, diff.json and session.json.", "DIR"},
  });
  addVerifierOptions(p, "verifier-settings");
  addModelOptions(p, replanVlmOptions());
  addModelOptions(p, supervisorModelOptions());
  addSceneSegmenterOption(p);
}

Result<nlohmann::json> readReplanJson(const std::string& path) {
  auto text = readFile(path, 64ull * 1024 * 1024);
  if (!text) return Error{text.error()};
  return parseJsonBounded(*text, path);
}

// The planned session: its task, its final plan and the scene it was planned on (as the session
// names it: relative to where plan ran, else to the session's folder).
struct ReplanSession {
  std::string path;
  std::string task;
  nlohmann::json plan;
  std::string scenePath;
};

Result<ReplanSession> readReplanSession(const std::string& dir) {
  ReplanSession s;
  s.path = dir + "/session.json";
  auto j = readReplanJson(s.path);
  if (!j) return Error{j.error()};
  if (!j->is_object()) return makeError(s.path + ": not a session of 'groundwork plan' (expected a JSON object)");
  const nlohmann::json plan = j->value("final_plan", nlohmann::json());
  if (!plan.is_object())
    return makeError(s.path + ": the session has no plan (outcome " + j->value("outcome", std::string("unknown")) + ": " +
                     j->value("reason", std::string("no reason given")) + "), so there is nothing to re-plan");
  s.plan = plan;
  s.task = j->value("task", std::string());
  if (s.task.empty()) return makeError(s.path + ": the session names no task");
  const std::string scene = j->value("scene", std::string());
  if (scene.empty()) return makeError(s.path + ": the session names no scene");
  std::error_code ec;
  s.scenePath = scene;
  if (!std::filesystem::exists(scene, ec) && std::filesystem::path(scene).is_relative() &&
      std::filesystem::exists(dir + "/" + scene, ec))
    s.scenePath = dir + "/" + scene;
  return s;
}

}  // namespace

int runReplan(int argc, char** argv) {
  QCommandLineParser p;
  addReplanOptions(p);
  if (auto code = parseOrExit(p, argumentsOf(argc, argv),
                              "Re-plans the steps of a planned session that remain after K have run, on a "
                              "newer view of the cell, and writes OUT/plan.json and OUT/diff.json."))
    return *code;
  for (const char* required : {"session", "scene", "after-step", "out"})
    if (!p.isSet(required)) return usage(std::string("--") + required + " is required");
  const auto k = integer(p, "after-step", 0, static_cast<long long>(plan::kMaxPlanSteps));
  if (!k) return usage(k.error());
  auto settings = readLoopSettings(p, false);
  if (!settings) return usage(settings.error());
  auto vlmConfig = modelConfig(p, replanVlmOptions());
  if (!vlmConfig) return usage(vlmConfig.error());
  auto slmConfig = supervisorConfig(p);
  if (!slmConfig) return usage(slmConfig.error());

  auto session = readReplanSession(opt(p, "session"));
  if (!session) return fail(session.error());
  auto approvedPlan = plan::planFromJson(session->plan, session->path + ": final_plan");
  if (!approvedPlan) return fail(approvedPlan.error());
  const std::size_t n = approvedPlan->steps.size();
  if (static_cast<std::size_t>(*k) >= n)
    return usage("--after-step " + std::to_string(*k) + ": the plan in " + session->path + " has " + std::to_string(n) +
                 " steps; K must be 0 to " + std::to_string(n == 0 ? 0 : n - 1) + " (at least one step must remain)");
  auto approvedScene = plan::loadScene(session->scenePath);
  if (!approvedScene) return fail("the session's scene: " + approvedScene.error());

  const std::string out = opt(p, "out");
  if (!p.isSet("image") && (vlmConfig->kind == "openai" || vlmConfig->kind == "ollama") &&
      !isSceneDescription(opt(p, "scene")))
    return usage("--image is required with --backend " + vlmConfig->kind);
  auto planScene = resolvePlanScene(opt(p, "scene"), out + "/perceived", opt(p, "segmenter"));
  if (!planScene) return fail(planScene.error());
  auto scene = plan::loadScene(planScene->scenePath);
  if (!scene) return fail(scene.error());

  loop::ReplanRequest request;
  request.task = session->task;
  request.approvedPlan = session->plan;
  request.approvedScene = &*approvedScene;
  request.scene = &*scene;
  request.executed = static_cast<std::size_t>(*k);
  request.settings = *settings;
  request.sceneRef = planScene->scenePath;
  const std::string imagePath = p.isSet("image") ? opt(p, "image") : planScene->imagePath;
  if (!imagePath.empty()) {
    auto image = loadChatImage(imagePath);
    if (!image) return fail(image.error());
    request.images.push_back(std::move(image.value()));
    request.imageRef = imagePath;
  }
  if (auto st = ensureDirectory(out); !st) return fail(st.error());
  document::LoopJobRecord record;
  // The loop as `groundwork plan` runs it (document/loop_job.h), on the setup's scene and settings.
  auto result = loop::replan(request, [&](const loop::ReplanSetup& setup) {
    document::LoopJob job;
    job.task = request.task;
    job.scene = setup.scene;
    job.sceneRef = request.sceneRef;
    job.images = request.images;
    job.imageRef = request.imageRef;
    job.settings = setup.settings;
    job.vlm = *vlmConfig;
    job.slm = *slmConfig;
    job.promptsFolder = opt(p, "prompts");
    if (!p.isSet("no-archive")) job.archivePath = p.isSet("archive") ? opt(p, "archive") : archive::defaultArchivePath();
    job.archiveRequired = true;
    job.client = "groundwork replan";
    return document::runLoopJob(job, loop::LoopListener(), nullptr, &record);
  });
  if (!result) return fail(result.error());

  nlohmann::json loopSession = loop::sessionJson(result->outcome);
  loopSession["task"] = request.task;
  loopSession["scene"] = request.sceneRef;
  loopSession["replan"] = {{"session", session->path}, {"after_step", *k}, {"state", result->state.toJson()}};
  if (auto st = writeFile(out + "/session.json", dumpLenient(loopSession, 2) + "\n"); !st) return fail(st.error());
  if (!result->hasPlan())
    return fail("the re-plan gave no plan (" + result->outcome.outcome + ": " + result->outcome.reason + "); see " + out +
                "/session.json");
  nlohmann::json whole = result->plan;
  whole["executed_prefix"] = loop::executedPrefixToJson(result->state, session->plan);
  whole["replan"] = {{"session", session->path}, {"after_step", *k}, {"outcome", result->outcome.outcome},
                     {"reason", result->outcome.reason}};
  if (auto st = writeFile(out + "/plan.json", dumpLenient(whole, 2) + "\n"); !st) return fail(st.error());
  if (auto st = writeFile(out + "/diff.json", dumpLenient(result->diff.toJson(), 2) + "\n"); !st) return fail(st.error());
  const nlohmann::json summary = {{"outcome", result->outcome.outcome},
                                  {"reason", result->outcome.reason},
                                  {"after_step", *k},
                                  {"held", result->state.held.empty() ? nlohmann::json() : nlohmann::json(result->state.held)},
                                  {"unchanged", result->diff.unchanged.size()},
                                  {"changed", result->diff.changed},
                                  {"added", result->diff.added.size()},
                                  {"removed", result->diff.removed},
                                  {"plan", out + "/plan.json"},
                                  {"diff", out + "/diff.json"},
                                  {"archive_session", record.sessionId >= 0 ? nlohmann::json(record.sessionId) : nlohmann::json()}};
  std::printf("%s\n", dumpLenient(summary).c_str());
  return 0;
}

}  // namespace gw::app
