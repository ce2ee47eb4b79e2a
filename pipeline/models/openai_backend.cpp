#include "models/openai_backend.h"

#include "models/answer.h"
#include "models/base64.h"
#include "models/json_schema.h"
#include "models/stream_parsers.h"

#include <chrono>
#include <cstdlib>

using nlohmann::json;

namespace gw {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

std::string envOr(const char* name, const std::string& fallback) {
  const char* value = std::getenv(name);
  return value && *value ? std::string(value) : fallback;
}

// Collects the answer from chat.completion.chunk events.
struct ChunkCollector {
  std::function<void(const std::string&)> onText;
  std::string text, finishReason, model, error;
  Usage usage;
  bool done = false;

  void reset() {
    text.clear(), finishReason.clear(), model.clear(), error.clear();
    usage = {};
    done = false;
  }
  bool onEvent(const std::string&, const std::string& data) {
    if (data == "[DONE]") {
      done = true;
      return true;
    }
    const json chunk = json::parse(data, nullptr, false);
    if (!chunk.is_object()) {
      error = "a stream event is not JSON: '" + excerpt(data, 80) + "'";
      return false;
    }
    if (chunk.contains("error")) {
      const auto& e = chunk["error"];
      error = e.is_object() ? e.value("message", e.dump()) : e.is_string() ? e.get<std::string>() : e.dump();
      return false;
    }
    if (chunk.contains("model") && chunk["model"].is_string()) model = chunk["model"].get<std::string>();
    if (auto u = chunk.find("usage"); u != chunk.end() && u->is_object()) {
      usage.promptTokens = u->value("prompt_tokens", 0);
      usage.completionTokens = u->value("completion_tokens", 0);
    }
    const auto choices = chunk.find("choices");
    if (choices == chunk.end() || !choices->is_array() || choices->empty()) return true;
    const auto& choice = (*choices)[0];
    if (choice.contains("finish_reason") && choice["finish_reason"].is_string())
      finishReason = choice["finish_reason"].get<std::string>();
    if (choice.contains("delta") && choice["delta"].is_object()) {
      const auto& delta = choice["delta"];
      if (delta.contains("content") && delta["content"].is_string()) {
        const auto& piece = delta["content"].get_ref<const std::string&>();
        text += piece;
        if (onText && !piece.empty()) onText(piece);
      }
    }
    return true;
  }
};

struct Completion {
  std::string text, finishReason, model;
  Usage usage;
};

std::string contentText(const json& content) {
  if (content.is_string()) return content.get<std::string>();
  std::string text;
  if (content.is_array())
    for (const auto& part : content)
      if (part.is_object() && part.value("type", "") == "text" && part.contains("text") && part["text"].is_string())
        text += part["text"].get<std::string>();
  return text;
}

Result<Completion> parseCompletion(const std::string& body, const std::string& url) {
  const json reply = json::parse(body, nullptr, false);
  const std::string unexpected = "unexpected reply: " + url + " did not answer with a chat completion";
  if (!reply.is_object()) return makeError(unexpected + " (it begins: '" + excerpt(body, 80) + "')");
  if (reply.contains("error")) {
    const auto& e = reply["error"];
    return makeError(unexpected + ": " + excerpt(e.is_object() ? e.value("message", e.dump()) : e.dump(), 200));
  }
  const auto choices = reply.find("choices");
  if (choices == reply.end() || !choices->is_array() || choices->empty() || !(*choices)[0].is_object())
    return makeError(unexpected + " (no choices)");
  const auto& choice = (*choices)[0];
  const json message = choice.value("message", json::object());
  Completion c;
  if (message.is_object()) {
    if (message.contains("content")) c.text = contentText(message["content"]);
    if (c.text.empty() && message.contains("refusal") && message["refusal"].is_string())
      return makeError("the model refused: " + excerpt(message["refusal"].get<std::string>(), 200));
  }
  if (choice.contains("finish_reason") && choice["finish_reason"].is_string())
    c.finishReason = choice["finish_reason"].get<std::string>();
  if (reply.contains("model") && reply["model"].is_string()) c.model = reply["model"].get<std::string>();
  if (auto u = reply.find("usage"); u != reply.end() && u->is_object()) {
    c.usage.promptTokens = u->value("prompt_tokens", 0);
    c.usage.completionTokens = u->value("completion_tokens", 0);
  }
  return c;
}

bool mentionsStructuredOutput(const std::string& body) {
  for (const char* word : {"response_format", "json_schema", "schema", "structured"})
    if (body.find(word) != std::string::npos) return true;
  return false;
}

}  // namespace

Result<StructuredOutput> structuredOutputFromName(const std::string& name) {
  if (name == "auto") return StructuredOutput::Auto;
  if (name == "json_schema") return StructuredOutput::JsonSchema;
  if (name == "json_object") return StructuredOutput::JsonObject;
  if (name == "instruction") return StructuredOutput::Instruction;
  return makeError("unknown structured-output mode '" + name + "' (auto, json_schema, json_object, instruction)");
}

std::string structuredOutputName(StructuredOutput mode) {
  switch (mode) {
    case StructuredOutput::Auto: return "auto";
    case StructuredOutput::JsonSchema: return "json_schema";
    case StructuredOutput::JsonObject: return "json_object";
    case StructuredOutput::Instruction: return "instruction";
  }
  return "auto";
}

OpenAiOptions withOpenAiEnvironment(OpenAiOptions options) {
  if (options.baseUrl.empty()) options.baseUrl = envOr("OPENAI_BASE_URL", "https://api.openai.com/v1");
  if (options.apiKey.empty()) options.apiKey = envOr("OPENAI_API_KEY", "");
  return options;
}

std::string imageDataUrl(const ChatImage& image) {
  return "data:" + image.mimeType + ";base64," + base64Encode(image.bytes);
}

std::string jsonOnlyInstruction(const json& schema) {
  return "Answer with exactly one JSON object and nothing else: no prose, no markdown fence. "
         "The object must conform to this JSON Schema:\n" +
         schemaForServer(schema).dump(-1, ' ', false, json::error_handler_t::replace);
}

json openAiRequestBody(const ChatRequest& request, const OpenAiOptions& options, StructuredOutput mode) {
  const bool schema = !request.responseSchema.is_null();
  std::string system = request.system;
  if (schema && (mode == StructuredOutput::Instruction || mode == StructuredOutput::JsonObject))
    system += (system.empty() ? "" : "\n\n") + jsonOnlyInstruction(request.responseSchema);
  json messages = json::array();
  if (!system.empty()) messages.push_back({{"role", "system"}, {"content", system}});
  if (request.images.empty()) {
    messages.push_back({{"role", "user"}, {"content", request.user}});
  } else {
    json parts = json::array({{{"type", "text"}, {"text", request.user}}});
    for (const auto& image : request.images) {
      json url = {{"url", imageDataUrl(image)}};
      if (!options.imageDetail.empty()) url["detail"] = options.imageDetail;
      parts.push_back({{"type", "image_url"}, {"image_url", url}});
    }
    messages.push_back({{"role", "user"}, {"content", parts}});
  }
  json body = {{"model", options.model}, {"messages", messages}, {"temperature", request.temperature}};
  body[options.maxCompletionTokens ? "max_completion_tokens" : "max_tokens"] = request.maxTokens;
  if (options.stream) {
    body["stream"] = true;
    body["stream_options"] = {{"include_usage", true}};
  }
  if (schema && mode == StructuredOutput::JsonObject) body["response_format"] = {{"type", "json_object"}};
  if (schema && (mode == StructuredOutput::JsonSchema || mode == StructuredOutput::Auto)) {
    const std::string name = request.schemaName.empty() ? "answer" : request.schemaName;
    body["response_format"] = {{"type", "json_schema"},
                               {"json_schema",
                                {{"name", name},
                                 {"schema", schemaForServer(request.responseSchema)},
                                 {"strict", options.strictSchema}}}};
  }
  return body;
}

OpenAiBackend::OpenAiBackend(OpenAiOptions options)
    : options_(std::move(options)), mode_(static_cast<int>(options_.structured)) {}

std::string OpenAiBackend::endpoint() const { return joinUrl(options_.baseUrl, "/chat/completions"); }

Result<ChatReply> OpenAiBackend::exchange(const ChatRequest& request, StructuredOutput mode,
                                          const CancelFlag* cancel, HttpResponse* failed) {
  const json body = openAiRequestBody(request, options_, mode);
  HttpRequest http;
  http.url = endpoint();
  http.body = body.dump(-1, ' ', false, json::error_handler_t::replace);
  http.secret = options_.apiKey;
  if (!options_.apiKey.empty()) http.headers.push_back("Authorization: Bearer " + options_.apiKey);
  ChunkCollector collector;
  collector.onText = options_.onText;
  SseParser sse([&collector](const std::string& e, const std::string& d) { return collector.onEvent(e, d); });
  if (options_.stream) {
    http.headers.push_back("Accept: text/event-stream");
    http.onData = [&sse](const char* data, std::size_t n) { return sse.feed(data, n); };
    http.onRetry = [&] {
      collector.reset();
      sse.reset();
    };
  }
  auto response = httpPost(http, options_.http, cancel);
  if (!response) {
    if (response.error().rfind("aborted:", 0) == 0)
      return makeError(redactSecret("unexpected reply: the stream from " + http.url + " " +
                                        (sse.overflowed() ? "has a line longer than the limit" : collector.error),
                                    options_.apiKey));
    return Error{response.error()};
  }
  if (response->status < 200 || response->status >= 300) {
    if (failed) *failed = *response;
    return makeError(describeHttpError(*response, http.url, options_.apiKey));
  }
  Completion completion;
  if (options_.stream && response->contentType.find("text/event-stream") != std::string::npos) {
    if (!sse.finish() && !collector.error.empty())
      return makeError(redactSecret("unexpected reply: the stream from " + http.url + " " + collector.error,
                                    options_.apiKey));
    if (!collector.done && collector.finishReason.empty())
      return makeError("network error: the stream from " + http.url + " ended before the answer was complete");
    completion = {collector.text, collector.finishReason, collector.model, collector.usage};
  } else {
    auto parsed = parseCompletion(response->body, http.url);
    if (!parsed) return makeError(redactSecret(parsed.error(), options_.apiKey));
    completion = std::move(parsed.value());
  }
  ChatReply reply;
  reply.backend = name();
  reply.model = completion.model.empty() ? options_.model : completion.model;
  reply.request = body;
  reply.raw = redactSecret(completion.text, options_.apiKey);
  reply.usage = completion.usage;
  reply.latencyMs = response->elapsedMs;
  auto check = interpretAnswer(reply.raw, request.responseSchema, "the model '" + reply.model + "' at " + http.url);
  reply.parsed = std::move(check.parsed);
  reply.answerError = std::move(check.error);
  if (!reply.answerError.empty() && completion.finishReason == "length")
    reply.answerError += " (the answer was cut off at the token limit of " + std::to_string(request.maxTokens) + ")";
  return reply;
}

Result<ChatReply> OpenAiBackend::chat(const ChatRequest& request, const CancelFlag* cancel) {
  const auto started = Clock::now();
  const StructuredOutput configured = structuredMode();
  const StructuredOutput first = configured == StructuredOutput::Auto ? StructuredOutput::JsonSchema : configured;
  HttpResponse refused;
  auto reply = exchange(request, first, cancel, &refused);
  if (!reply && configured == StructuredOutput::Auto && !request.responseSchema.is_null() &&
      refused.status == 400 && mentionsStructuredOutput(refused.body)) {
    mode_ = static_cast<int>(StructuredOutput::Instruction);
    reply = exchange(request, StructuredOutput::Instruction, cancel, nullptr);
  }
  if (reply) reply->latencyMs = msSince(started);
  return reply;
}

}  // namespace gw
