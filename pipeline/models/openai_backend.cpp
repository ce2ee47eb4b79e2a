#include "models/openai_backend.h"

#include "core/json_limits.h"
#include "models/answer.h"
#include "core/encoding.h"
#include "models/json_schema.h"
#include "models/reply_fields.h"
#include "models/reply_parsers.h"
#include "models/stream_parsers.h"

#include <chrono>
#include <cstdlib>

using nlohmann::json;

namespace gw::models {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

std::string envOr(const char* name, const std::string& fallback) {
  const char* value = std::getenv(name);
  return value && *value ? std::string(value) : fallback;
}

// The text of the server's "error" member: a string, or an object with a string "message".
std::string errorText(const json& reply, ReplyFields& fields) {
  const json& e = reply["error"];
  if (e.is_string()) return e.get<std::string>();
  if (e.is_object()) {
    if (auto message = fields.text(e, "message", "error.message")) return *message;
    if (!fields.ok()) return fields.problem();
    return excerpt(e.dump(-1, ' ', false, json::error_handler_t::replace), 200);
  }
  return "error is " + jsonKindPhrase(e) + ": " + excerpt(e.dump(-1, ' ', false, json::error_handler_t::replace), 80);
}

void readUsage(const json& reply, ReplyFields& fields, Usage& usage) {
  const json* u = fields.object(reply, "usage", "usage");
  if (!u) return;
  if (auto n = fields.count(*u, "prompt_tokens", "usage.prompt_tokens")) usage.promptTokens = *n;
  if (auto n = fields.count(*u, "completion_tokens", "usage.completion_tokens")) usage.completionTokens = *n;
}

// The first choice, when the reply has one; a wrong type is a problem in `fields`.
const json* firstChoice(const json& reply, ReplyFields& fields) {
  const json* choices = fields.array(reply, "choices", "choices");
  if (!choices || choices->empty()) return nullptr;
  const json& choice = (*choices)[0];
  if (!choice.is_object()) {
    fields.wrongType("choices[0]", choice, "an object");
    return nullptr;
  }
  return &choice;
}

std::string contentText(const json& message, ReplyFields& fields) {
  const auto it = message.find("content");
  if (it == message.end() || it->is_null()) return {};
  if (it->is_string()) return it->get<std::string>();
  if (!it->is_array()) {
    fields.wrongType("choices[0].message.content", *it, "a string or an array of parts");
    return {};
  }
  std::string text;
  for (std::size_t i = 0; i < it->size(); ++i) {
    const json& part = (*it)[i];
    const std::string path = "choices[0].message.content[" + std::to_string(i) + "]";
    if (!part.is_object()) {
      fields.wrongType(path, part, "an object");
      return {};
    }
    const auto type = fields.text(part, "type", path + ".type");
    const auto partText = fields.text(part, "text", path + ".text");
    if (!fields.ok()) return {};
    if (type == "text" && partText) text += *partText;
  }
  return text;
}

bool mentionsStructuredOutput(const std::string& body) {
  for (const char* word : {"response_format", "json_schema", "schema", "structured"})
    if (body.find(word) != std::string::npos) return true;
  return false;
}

}  // namespace

Result<Completion> parseCompletion(const std::string& body, const std::string& url, const std::string& secret) {
  const auto parsed = parseJsonBounded(body, "the reply");
  if (!parsed && parsed.error().find("nested more than") != std::string::npos)
    return makeError("unexpected reply: " + url + ": " + parsed.error());
  const json reply = parsed ? *parsed : json();
  const std::string unexpected = "unexpected reply: " + url + " did not answer with a chat completion";
  if (!reply.is_object())
    return makeError(unexpected + " (it begins: '" + excerpt(redactSecret(body, secret), 80) + "')");
  ReplyFields fields;
  if (reply.contains("error") && !reply["error"].is_null())
    return makeError(unexpected + ": " + excerpt(redactSecret(errorText(reply, fields), secret), 200));
  const json* choice = firstChoice(reply, fields);
  if (!fields.ok()) return makeError(unexpected + ": " + fields.problem());
  if (!choice) return makeError(unexpected + " (no choices)");
  Completion c;
  if (const json* message = fields.object(*choice, "message", "choices[0].message")) {
    c.text = contentText(*message, fields);
    const auto refusal = fields.text(*message, "refusal", "choices[0].message.refusal");
    if (fields.ok() && c.text.empty() && refusal)
      return makeError("the model refused: " + excerpt(redactSecret(*refusal, secret), 200));
  }
  if (auto reason = fields.text(*choice, "finish_reason", "choices[0].finish_reason")) c.finishReason = *reason;
  if (auto m = fields.text(reply, "model", "model")) c.model = *m;
  readUsage(reply, fields, c.usage);
  if (!fields.ok()) return makeError(unexpected + ": " + fields.problem());
  return c;
}

void ChunkCollector::reset() {
  text.clear(), finishReason.clear(), model.clear(), error.clear();
  usage = {};
  done = false;
  shown = 0;
}
void ChunkCollector::show(bool final) {
  if (!onText) return;
  const bool redacting = secret.size() >= 4;
  const std::size_t hold = redacting && !final ? secret.size() - 1 : 0;
  const std::size_t limit = text.size() > hold ? text.size() - hold : 0;
  std::string piece;
  while (shown < limit) {
    const auto at = redacting ? text.find(secret, shown) : std::string::npos;
    if (at != std::string::npos && (at < limit || final)) {
      piece.append(text, shown, at - shown).append("[redacted]");
      shown = at + secret.size();
    } else {
      piece.append(text, shown, limit - shown);
      shown = limit;
    }
  }
  if (!piece.empty()) onText(piece);
}
bool ChunkCollector::onEvent(const std::string&, const std::string& data) {
  if (data == "[DONE]") {
    done = true;
    return true;
  }
  const auto parsed = parseJsonBounded(data, "a stream event");
  const json chunk = parsed ? *parsed : json();
  if (!chunk.is_object()) {
    error = "a stream event is not JSON: '" + excerpt(redactSecret(data, secret), 80) + "'";
    return false;
  }
  ReplyFields fields;
  if (chunk.contains("error") && !chunk["error"].is_null()) {
    error = "reported an error: " + redactSecret(errorText(chunk, fields), secret);
    return false;
  }
  if (auto m = fields.text(chunk, "model", "model")) model = *m;
  readUsage(chunk, fields, usage);
  std::string piece;
  if (const json* choice = firstChoice(chunk, fields)) {
    if (auto reason = fields.text(*choice, "finish_reason", "choices[0].finish_reason")) finishReason = *reason;
    if (const json* delta = fields.object(*choice, "delta", "choices[0].delta"))
      if (auto content = fields.text(*delta, "content", "choices[0].delta.content")) piece = *content;
  }
  if (!fields.ok()) {
    error = "has an event that is not a chat.completion.chunk: " + fields.problem();
    return false;
  }
  text += piece;
  show(false);
  return true;
}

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
  collector.secret = options_.apiKey;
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
    collector.show(true);
    completion = {collector.text, collector.finishReason, collector.model, collector.usage};
  } else {
    auto parsed = parseCompletion(response->body, http.url, options_.apiKey);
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

}  // namespace gw::models
