// groundwork bench loop: the supervision loop's own cost per iteration, outside the model call:
// the prompt and request build, the reply's parse, the verifier, the supervisor and the archive
// write (the loop with the offline planner, timed without its calls), plus the request body an
// HTTP backend sends (OpenAI chat completions with the image as a data URL). The image is encoded
// once per frame, PNG or JPEG by --image-format, and that encoding is timed on its own.
#include "commands/bench.h"
#include "core/json_limits.h"
#include "commands/cli.h"
#include "commands/locations.h"

#include "bench/timing.h"
#include "document/loop_job.h"
#include "document/prompt_image.h"
#include "models/openai_backend.h"
#include "models/session.h"
#include "perception/perception.h"
#include "plan/scene.h"

#include <QTemporaryDir>

#include <chrono>

namespace gw::app {
namespace {

// The offline planner answers the same complete plan every time, and the loop rightly stops after
// a round that leaves nothing to correct: one round, whatever --iterations says. So that every
// requested round runs, the model is a replay of the offline planner's answer, one call per round,
// each marked incomplete (flag 0, "more steps follow") with an issue naming its round, so that no
// round is accepted, stuck or a repeat of the one before. The replay's latency is recorded as 0:
// its own cost (summarising the request) stays in the overhead.
Result<std::string> writeRoundsReplay(const models::ChatRequest& request, const models::ChatReply& offline, int rounds,
                                      const std::string& folder) {
  if (!offline.parsed.is_object()) return makeError("the offline planner gave no plan to replay");
  std::vector<models::RecordedCall> calls;
  for (int round = 1; round <= rounds; ++round) {
    models::RecordedCall call;
    call.chatRequest = models::summarizeChatRequest(request);
    call.reply = offline;
    call.reply.parsed["flag"] = 0;
    call.reply.parsed["issues"] = {"bench round " + std::to_string(round) + " of " + std::to_string(rounds) +
                                   ": more steps follow"};
    call.reply.raw = dumpLenient(call.reply.parsed);
    call.reply.latencyMs = 0;
    call.reply.answerError.clear();
    calls.push_back(std::move(call));
  }
  const std::string path = folder + "/rounds_replay.json";
  if (auto st = saveSession(path, calls); !st) return Error{st.error()};
  return path;
}

}  // namespace

int benchLoop(int argc, char** argv) {
  QCommandLineParser p;
  p.addOptions({{"pcd", "Organized colour PCD perceived for the scene and the image.", "FILE",
                 QString::fromStdString(samplePcd())},
                {"task", "The task (default: pick the scene's first object, by the name perceive gave it).", "TEXT"},
                {"iterations", "Loop rounds per run (no plan is accepted, so every round runs).", "N", "5"},
                {"image-format", "How the image is encoded for the model: png or jpeg.", "F", "png"},
                {"repeats", "Timed runs (median reported).", "N", "5"},
                {"out", "Also write the JSON line to this file.", "FILE", "bench_loop.json"}});
  if (auto code = parseOrExit(p, argumentsOf(argc, argv),
                              "Benchmarks the supervision loop's overhead per iteration outside the model call."))
    return *code;
  const auto iterationsOption = integer(p, "iterations", 1, 50);
  if (!iterationsOption) return usage(iterationsOption.error());
  const auto repeatsOption = integer(p, "repeats", 1, 100);
  if (!repeatsOption) return usage(repeatsOption.error());
  const int iterations = int(*iterationsOption), repeats = int(*repeatsOption);
  const auto imageFormat = document::parseImageFormat(opt(p, "image-format"));
  if (!imageFormat) return usage("--image-format: " + imageFormat.error());
  const std::string format = document::imageFormatName(*imageFormat);

  cv::setNumThreads(1);
  auto frame = openFrame("pcd", {opt(p, "pcd")});
  if (!frame) return fail(frame.error());
  segmentation::TabletopSegmenter segmenter;
  auto perceived = perception::runPerception(*frame, {}, segmenter, perception::PerceptionOptions{});
  if (!perceived) return fail(perceived.error());
  QTemporaryDir dir;
  if (!dir.isValid()) return fail("cannot make a temporary folder");
  const std::string folder = dir.path().toStdString();
  if (auto st = perception::writePerceptionOutputs(*perceived, folder); !st) return fail(st.error());
  auto scene = plan::loadScene(folder + "/scene.json");
  if (!scene) return fail(scene.error());

  // As the workbench and `plan` encode it (document/prompt_image.h), once per frame.
  models::ChatImage image;
  const bench::Timing encode = bench::medianMs(repeats, [&] {
    auto encoded = document::encodeChatImage(perceived->annotated, *imageFormat);
    if (encoded) image = std::move(*encoded);
  });
  if (image.bytes.empty()) return fail("the annotated image cannot be encoded as " + format);

  document::LoopJob job;
  // The tabletop segmenter names objects object_1, ...: "the mug" is no object the planner knows,
  // and a task it cannot plan ends the loop in its first round.
  if (p.isSet("task")) job.task = opt(p, "task");
  else if (!scene->objects.empty()) job.task = "pick " + scene->objects.front().name;
  else return fail("the scene has no object to pick; give --task");
  job.scene = *scene;
  job.images = {image};
  job.sceneRef = folder + "/scene.json";
  job.settings.maxIterations = iterations;
  job.settings.tau = 0.9999;  // (tau < 1) and every answer incomplete: no round is accepted
  job.settings.fallback = false;
  job.archivePath = folder + "/archive.sqlite";
  job.client = "groundwork bench loop";
  {
    document::LoopJob once = job;
    once.settings.maxIterations = 1;
    once.archivePath.clear();
    auto first = document::runLoopJob(once, {}, nullptr);
    if (!first) return fail(first.error());
    if (first->iterations.empty()) return fail("the offline planner was not asked");
    auto replay = writeRoundsReplay(first->iterations.front().request, first->iterations.front().reply,
                                    iterations, folder);
    if (!replay) return fail(replay.error());
    job.vlm.kind = "replay";
    job.vlm.replayPath = *replay;
    job.vlm.replayStrict = false;  // later rounds' prompts carry the feedback of the one before
  }

  std::vector<double> perIterationCpu, perIterationWall, modelMs, bodyMs;
  int rounds = 0;
  std::string stopped;
  for (int run = 0; run <= repeats; ++run) {  // the first run opens the archive and warms up
    const double cpu0 = bench::threadCpuMs();
    const auto start = std::chrono::steady_clock::now();
    auto outcome = document::runLoopJob(job, {}, nullptr);
    const double wall = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    const double cpu = bench::threadCpuMs() - cpu0;
    if (!outcome) return fail(outcome.error());
    double model = 0;
    for (const auto& it : outcome->iterations) model += it.reply.latencyMs;
    rounds = static_cast<int>(outcome->iterations.size());
    stopped = outcome->outcome + ": " + outcome->reason;
    if (run == 0 || rounds == 0) continue;
    perIterationCpu.push_back((cpu - model) / rounds);
    perIterationWall.push_back((wall - model) / rounds);
    modelMs.push_back(model / rounds);
    // What an HTTP backend adds per call: the request body with the image as a data URL.
    const auto& request = outcome->iterations.back().request;
    bodyMs.push_back(bench::medianMs(3, [&] {
      (void)dumpLenient(models::openAiRequestBody(request, models::OpenAiOptions{}, models::StructuredOutput::JsonSchema));
    }).cpuMs);
  }
  const double loopCpu = bench::median(perIterationCpu), loopWall = bench::median(perIterationWall);
  const double body = bench::median(bodyMs);
  const nlohmann::json line = {{"task", job.task},
                               {"iterations", rounds},
                               {"iterations_requested", iterations},
                               {"loop_outcome", stopped},
                               {"model", "replay of the offline planner's plan, incomplete each round"},
                               {"image_format", format},
                               {"image_bytes", image.bytes.size()},
                               {"encode_ms_per_frame", encode.cpuMs},
                               {"loop_ms_per_iteration", loopCpu},
                               {"loop_wall_ms_per_iteration", loopWall},
                               {"request_body_ms_per_iteration", body},
                               {"overhead_ms_per_iteration", loopCpu + body},
                               {"overhead_wall_ms_per_iteration", loopWall + body},
                               {"model_ms_per_iteration", bench::median(modelMs)},
                               {"threads", 1},
                               {"repeats", repeats},
                               {"clock", "thread CPU time (wall where named), medians; model calls excluded"}};
  return bench::report(line, opt(p, "out")) ? 0 : 1;
}

}  // namespace gw::app
