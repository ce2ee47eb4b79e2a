#include "models/backend_factory.h"

#include "models/offline_planner.h"
#include "models/ollama_backend.h"
#include "models/session.h"

namespace gw::models {

namespace {

HttpOptions httpOptions(const BackendConfig& c) {
  HttpOptions http;
  http.totalTimeoutS = c.timeoutS;
  http.connectTimeoutS = std::min(c.connectTimeoutS, c.timeoutS);
  http.maxAttempts = c.maxAttempts;
  return http;
}

Result<std::unique_ptr<ModelBackend>> makeInner(const BackendConfig& c) {
  if (c.timeoutS <= 0) return makeError("the timeout must be more than 0 seconds");
  if (c.kind == "offline") return std::unique_ptr<ModelBackend>(new OfflinePlanner());
  if (c.kind == "replay") {
    if (c.replayPath.empty()) return makeError("the replay backend needs a recorded session file");
    auto replay = ReplayBackend::open(c.replayPath, ReplayOptions{c.replayStrict});
    if (!replay) return Error{replay.error()};
    return std::unique_ptr<ModelBackend>(std::move(replay.value()));
  }
  if (c.kind == "openai") {
    OpenAiOptions o;
    o.baseUrl = c.baseUrl;
    o.apiKey = c.apiKey;
    o.model = c.model;
    o.stream = c.stream;
    o.structured = c.structured;
    o.http = httpOptions(c);
    o.onText = c.onText;
    o = withOpenAiEnvironment(o);
    if (o.model.empty()) return makeError("the openai backend needs a model name");
    return std::unique_ptr<ModelBackend>(new OpenAiBackend(o));
  }
  if (c.kind == "ollama") {
    OllamaOptions o;
    o.baseUrl = c.baseUrl;
    o.model = c.model;
    o.stream = c.stream;
    o.schemaFormat = c.structured != StructuredOutput::Instruction;
    o.http = httpOptions(c);
    o.onText = c.onText;
    o = withOllamaEnvironment(o);
    if (o.model.empty()) return makeError("the ollama backend needs a model name");
    return std::unique_ptr<ModelBackend>(new OllamaBackend(o));
  }
  return makeError("unknown backend '" + c.kind + "' (" + backendKinds() + ")");
}

}  // namespace

const char* backendKinds() { return "openai, ollama, offline, replay"; }

Result<std::unique_ptr<ModelBackend>> makeBackend(const BackendConfig& config) {
  auto inner = makeInner(config);
  if (!inner || config.recordPath.empty()) return inner;
  auto recorder = RecordingBackend::create(std::move(inner.value()), config.recordPath, config.recordAppend);
  if (!recorder) return Error{recorder.error()};
  return std::unique_ptr<ModelBackend>(std::move(recorder.value()));
}

}  // namespace gw::models
