// `groundwork plan`: runs the supervision loop headless (VLM, verifier, optional supervisor model,
// up to N_max rounds, fallback, needs_operator), archives every round and writes DIR/session.json.
#include "archive/archive.h"
#include "core/json_limits.h"
#include "commands/backend_options.h"
#include "commands/cli.h"
#include "commands/commands.h"
#include "commands/plan_inputs.h"
#include "core/files.h"
#include "document/loop_job.h"
#include "document/prompt_image.h"
#include "models/backend_factory.h"
#include "prompts/prompt_builder.h"

#include <QCommandLineParser>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>

namespace gw::app {

namespace {

ModelOptions vlmOptions() {
  ModelOptions m;
  m.role = "the VLM";
  m.kinds = "The VLM: offline (default), openai, ollama or replay.";
  m.defaultKind = "offline";
  return m;
}

ModelOptions supervisorOptions() { return supervisorModelOptions(); }

void addPlanOptions(QCommandLineParser& p) {
  p.addOptions({
      {"scene", "scene.json written by 'groundwork perceive', or a scene description (perceived "
                "first into DIR/perceived).", "FILE"},
      {"image", "The annotated image (PNG or JPEG) sent to the VLM.", "FILE"},
      {"image-format", "Send the image as png or jpeg (encoded once; default: as the file is).", "FORMAT"},
      {"task", "The task, e.g. \"hang the headphones on the stand\".", "TEXT"},
      {"strategy", QString::fromStdString("Prompt strategy: " + prompts::vlmStrategyList() + " (default direct)."), "NAME", "direct"},
      {"max-iters", "N_max, the rounds before the fallback (default 5).", "N", "5"},
      {"tau", "Accept only above this confidence (default 0.8).", "T", "0.8"},
      {"eps", "The ROI has settled when it moves less than this (default 5).", "PX", "5"},
      {"no-fallback", "At N_max hand over to the operator without the fallback round."},
      {"archive", "The session archive (default: " + QString::fromStdString(archive::defaultArchivePath()) + ").", "FILE"},
      {"no-archive", "Do not archive this session."},
      {"prompts", "Folder whose templates override the built-in prompts/.", "DIR"},
      {"events", "Print every loop event as one JSON line on stdout."},
      {"out", "Output folder for session.json.", "DIR"},
  });
  addVerifierOptions(p, "verifier-settings");
  addModelOptions(p, vlmOptions());
  addModelOptions(p, supervisorOptions());
  addSceneSegmenterOption(p);
}

void printLoopEvent(const loop::LoopEvent& e) {
  const nlohmann::json line = {{"event", loop::eventTypeName(e.type)}, {"iteration", e.iteration},
                               {"kind", e.kind}, {"data", e.data}};
  std::printf("%s\n", line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
  std::fflush(stdout);
}

int report(const QCommandLineParser& p, const document::LoopJob& job, const loop::LoopOutcome& out,
           const document::LoopJobRecord& record) {
  nlohmann::json session = loop::sessionJson(out);
  session["task"] = job.task;
  session["scene"] = job.sceneRef;
  session["image"] = job.imageRef;
  session["settings"] = job.settings.toJson();
  const bool archived = record.sessionId >= 0;
  session["archive"] = archived ? nlohmann::json{{"path", record.archivePath}, {"session_id", record.sessionId}}
                                : nlohmann::json();
  const std::string path = opt(p, "out") + "/session.json";
  if (auto st = writeFile(path, dumpLenient(session, 2) + "\n"); !st) return fail(st.error());
  const nlohmann::json summary = {{"outcome", out.outcome}, {"reason", out.reason},
                                  {"iterations", out.iterations.size()}, {"session", path},
                                  {"archive_session", archived ? nlohmann::json(record.sessionId) : nlohmann::json()}};
  std::printf("%s\n", dumpLenient(summary).c_str());
  const bool answered = std::any_of(out.iterations.begin(), out.iterations.end(),
                                    [](const loop::Iteration& it) { return !it.reply.raw.empty(); });
  if (!answered && !out.iterations.empty()) return fail(out.reason);
  return 0;
}

}  // namespace

int runPlan(int argc, char** argv) {
  QCommandLineParser p;
  addPlanOptions(p);
  if (auto code = parseOrExit(p, argumentsOf(argc, argv),
                              "Plans a task with a VLM under the verifier and an optional "
                              "supervisor model, and writes DIR/session.json."))
    return *code;
  for (const char* required : {"scene", "task", "out"})
    if (!p.isSet(required)) return usage(std::string("--") + required + " is required");
  auto settings = readLoopSettings(p, true);
  if (!settings) return usage(settings.error());
  auto vlmConfig = modelConfig(p, vlmOptions());
  if (!vlmConfig) return usage(vlmConfig.error());
  std::optional<models::BackendConfig> slmConfig;
  if (p.isSet("supervisor-backend")) {
    auto c = modelConfig(p, supervisorOptions());
    if (!c) return usage(c.error());
    if (c->kind == "offline")
      return usage("--supervisor-backend offline: the offline planner plans, it cannot supervise");
    slmConfig = *c;
  }
  if (!p.isSet("image") && (vlmConfig->kind == "openai" || vlmConfig->kind == "ollama") &&
      !isSceneDescription(opt(p, "scene")))
    return usage("--image is required with --backend " + vlmConfig->kind);

  std::optional<document::ImageFormat> imageFormat;
  if (p.isSet("image-format")) {
    auto f = document::parseImageFormat(opt(p, "image-format"));
    if (!f) return usage("--image-format: " + f.error());
    imageFormat = *f;
  }

  auto planScene = resolvePlanScene(opt(p, "scene"), opt(p, "out") + "/perceived", opt(p, "segmenter"));
  if (!planScene) return fail(planScene.error());
  auto scene = plan::loadScene(planScene->scenePath);
  if (!scene) return fail(scene.error());
  // The same wiring as the workbench's (document/loop_job.h): backends, prompts, archive record.
  document::LoopJob job;
  job.task = opt(p, "task");
  job.scene = std::move(scene).value();
  job.sceneRef = planScene->scenePath;
  const std::string imagePath = p.isSet("image") ? opt(p, "image") : planScene->imagePath;
  if (!imagePath.empty()) {
    auto image = loadChatImage(imagePath);
    if (!image) return fail(image.error());
    if (imageFormat) {
      image = document::convertChatImage(*image, *imageFormat);
      if (!image) return fail(imagePath + ": " + image.error());
    }
    job.images.push_back(std::move(image.value()));
    job.imageRef = imagePath;
  }
  job.settings = *settings;
  job.vlm = *vlmConfig;
  job.slm = slmConfig;
  job.promptsFolder = opt(p, "prompts");
  if (!p.isSet("no-archive")) job.archivePath = p.isSet("archive") ? opt(p, "archive") : archive::defaultArchivePath();
  job.archiveRequired = true;
  job.client = "groundwork plan";
  if (auto st = ensureDirectory(opt(p, "out")); !st) return fail(st.error());
  document::LoopJobRecord record;
  auto out = document::runLoopJob(job, p.isSet("events") ? loop::LoopListener(printLoopEvent) : loop::LoopListener(),
                                  nullptr, &record);
  if (!out) return fail(out.error());
  return report(p, job, *out, record);
}

}  // namespace gw::app
