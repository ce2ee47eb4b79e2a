// `groundwork ask`: fills a prompt template from a scene.json and a task, sends it once to a model
// backend (OpenAI-compatible, Ollama, the offline planner, or a recorded session) and writes the
// request, the raw answer, the parsed plan, latency and token usage to one JSON file.
#include "commands/backend_options.h"
#include "commands/cli.h"
#include "commands/commands.h"
#include "commands/plan_inputs.h"

#include "core/files.h"
#include "core/numbers.h"
#include "models/backend_factory.h"
#include "prompts/prompt_builder.h"

#include <QCommandLineParser>
#include <QCoreApplication>
#include <QTemporaryDir>

#include <cmath>
#include <cstdio>
#include <string>

namespace gw::app {
namespace {


ModelOptions askModelOptions() {
  ModelOptions m;
  m.role = "the VLM";
  m.kinds = "openai, ollama, offline (default) or replay.";
  m.attempts = m.stream = m.structured = true;
  return m;
}

void addAskOptions(QCommandLineParser& p) {
  p.addOptions({
      {"scene", "scene.json written by `groundwork perceive`, or a scene description (perceived "
                "first; its annotated image is sent unless --image is given).", "FILE"},
      {"image", "The annotated image (PNG or JPEG) sent to the VLM.", "FILE"},
      {"task", "The task, e.g. \"put the mug on the plate\".", "TEXT"},
      {"strategy", QString::fromStdString("Prompt strategy: " + prompts::vlmStrategyList() + " (default direct)."), "NAME", "direct"},
      {"prompts", "Folder whose templates override the built-in prompts/.", "DIR"},
      {"feedback", "Supervisor feedback to include in the prompt.", "TEXT"},
      {"max-tokens", "Token limit of the answer (default 2048).", "N", "2048"},
      {"temperature", "Sampling temperature (default 0).", "T", "0"},
      {"out", "Output JSON file.", "FILE"},
  });
  addModelOptions(p, askModelOptions());
  addSceneSegmenterOption(p);
}

// `scene` receives the perceived scene the inputs point at.
Result<prompts::VlmPromptInputs> promptInputs(const QCommandLineParser& p, const std::string& perceiveDir,
                                     plan::Scene& scene) {
  prompts::VlmPromptInputs in;
  in.strategy = opt(p, "strategy");
  in.task = opt(p, "task");
  in.feedback = opt(p, "feedback");
  auto planScene = resolvePlanScene(opt(p, "scene"), perceiveDir, opt(p, "segmenter"));
  if (!planScene) return Error{planScene.error()};
  auto loaded = plan::loadScene(planScene->scenePath, false);
  if (!loaded) return Error{loaded.error()};
  scene = std::move(loaded).value();
  in.scene = &scene;
  const std::string imagePath = p.isSet("image") ? opt(p, "image") : planScene->imagePath;
  if (!imagePath.empty()) {
    auto image = loadChatImage(imagePath);
    if (!image) return Error{image.error()};
    in.images.push_back(std::move(image.value()));
  }
  auto tokens = number(p, "max-tokens", 1, 1e6);
  if (!tokens) return Error{tokens.error()};
  in.maxTokens = static_cast<int>(*tokens);
  auto temperature = number(p, "temperature", 0, 2);
  if (!temperature) return Error{temperature.error()};
  in.temperature = *temperature;
  return in;
}

nlohmann::json outputJson(const models::ChatReply& reply) {
  nlohmann::json out = {{"backend", reply.backend},
                        {"model", reply.model},
                        {"request", reply.request},
                        {"raw", reply.raw},
                        {"parsed", reply.parsed},
                        {"latency_ms", std::round(reply.latencyMs * 1000) / 1000},
                        {"usage", {{"prompt_tokens", reply.usage.promptTokens},
                                   {"completion_tokens", reply.usage.completionTokens}}}};
  if (!reply.answerError.empty()) out["answer_error"] = reply.answerError;
  return out;
}

}  // namespace

int runAsk(int argc, char** argv) {
  QCoreApplication app(argc, argv);
  QCommandLineParser parser;
  parser.setApplicationDescription(
      "Send one planning request to a model backend and write {request, raw, parsed, latency_ms, "
      "usage} to --out. The API key comes from $OPENAI_API_KEY and is never written anywhere.");
  parser.addHelpOption();
  addAskOptions(parser);
  if (!parser.parse(app.arguments())) return usage(parser.errorText().toStdString());
  if (parser.isSet("help")) {
    std::printf("%s", qPrintable(parser.helpText()));
    return 0;
  }
  if (!parser.positionalArguments().isEmpty())
    return usage("unexpected argument '" + parser.positionalArguments().first().toStdString() + "'");
  for (const char* required : {"scene", "task", "out"})
    if (!parser.isSet(required)) return usage(std::string("--") + required + " is required");
  const std::string strategy = opt(parser, "strategy");
  if (!prompts::isVlmStrategy(strategy)) return usage("--strategy must be " + prompts::vlmStrategyList());
  auto config = modelConfig(parser, askModelOptions());
  if (!config) return usage(config.error());
  QTemporaryDir perceived;
  plan::Scene scene;
  auto inputs = promptInputs(parser, perceived.path().toStdString(), scene);
  if (!inputs) return fail(inputs.error());
  if (inputs->images.empty() && (config->kind == "openai" || config->kind == "ollama"))
    std::fprintf(stderr, "groundwork ask: note: no --image, the model sees the text only\n");
  auto library = prompts::PromptLibrary::standard(opt(parser, "prompts"));
  if (!library) return fail(library.error());
  auto request = prompts::buildVlmRequest(*library, *inputs);
  if (!request) return fail(request.error());
  auto backend = models::makeBackend(*config);
  if (!backend) return fail(backend.error());
  auto reply = (*backend)->chat(*request);
  if (config->stream) std::fputs("\n", stderr);
  if (!reply) return fail(reply.error());
  const std::string out = opt(parser, "out");
  const auto text = outputJson(*reply).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  if (auto st = writeFile(out, text); !st) return fail(st.error());
  if (!reply->answerValid()) return fail(reply->answerError + " (the raw answer is in " + out + ")");
  std::printf("%s: %s answered in %s ms (%d + %d tokens)\n", out.c_str(), reply->model.c_str(),
              formatFixed(reply->latencyMs, 0).c_str(),
              reply->usage.promptTokens, reply->usage.completionTokens);
  return 0;
}

}  // namespace gw::app
