#include "models/ollama_backend.h"

#include "core/json_limits.h"
#include "models/answer.h"
#include "core/encoding.h"
#include "models/json_schema.h"
#include "models/openai_backend.h"
#include "models/reply_fields.h"
#include "models/reply_parsers.h"
#include "models/stream_parsers.h"

#include <chrono>
#include <cstdlib>

using nlohmann::json;

namespace gw::models {

json ollamaReplyJson(const std::string& text) {
  auto parsed = parseJsonBounded(text, "the reply");
  return parsed ? std::move(parsed).value() : json();
}

void OllamaAnswer::reset() { *this = OllamaAnswer{}; }

bool OllamaAnswer::take(const json& chunk, const std::function<void(const std::string&)>& onText) {
  if (!chunk.is_object()) {
    error = "a reply line is not a JSON object";
    return false;
  }
  ReplyFields fields;
  if (chunk.contains("error") && !chunk["error"].is_null()) {
    const json& e = chunk["error"];
    error = e.is_string() ? e.get<std::string>() : e.dump(-1, ' ', false, json::error_handler_t::replace);
    return false;
  }
  const auto name = fields.text(chunk, "model", "model");
  std::string piece;
  if (const json* m = fields.object(chunk, "message", "message"))
    piece = fields.text(*m, "content", "message.content").value_or("");
  const bool last = fields.flag(chunk, "done", "done").value_or(false);
  const auto reason = fields.text(chunk, "done_reason", "done_reason");
  const auto prompt = fields.count(chunk, "prompt_eval_count", "prompt_eval_count");
  const auto eval = fields.count(chunk, "eval_count", "eval_count");
  if (!fields.ok()) {
    error = "not an Ollama chat reply: " + fields.problem();
    return false;
  }
  if (name) model = *name;
  text += piece;
  if (onText && !piece.empty()) onText(piece);
  if (last) {
    done = true;
    doneReason = reason.value_or("");
    usage.promptTokens = prompt.value_or(0);
    usage.completionTokens = eval.value_or(0);
  }
  return true;
}

OllamaOptions withOllamaEnvironment(OllamaOptions options) {
  if (!options.baseUrl.empty()) return options;
  const char* host = std::getenv("OLLAMA_HOST");
  std::string base = host && *host ? host : "http://127.0.0.1:11434";
  if (base.find("://") == std::string::npos) base = "http://" + base;
  const auto any = base.find("://0.0.0.0");
  if (any != std::string::npos) base.replace(any + 3, 7, "127.0.0.1");  // a listen address, not a peer
  options.baseUrl = base;
  return options;
}

json ollamaRequestBody(const ChatRequest& request, const OllamaOptions& options) {
  const bool schema = !request.responseSchema.is_null();
  std::string system = request.system;
  if (schema && !options.schemaFormat)
    system += (system.empty() ? "" : "\n\n") + jsonOnlyInstruction(request.responseSchema);
  json messages = json::array();
  if (!system.empty()) messages.push_back({{"role", "system"}, {"content", system}});
  json user = {{"role", "user"}, {"content", request.user}};
  if (!request.images.empty()) {
    user["images"] = json::array();
    for (const auto& image : request.images) user["images"].push_back(base64Encode(image.bytes));
  }
  messages.push_back(user);
  json body = {{"model", options.model},
               {"messages", messages},
               {"stream", options.stream},
               {"options", {{"temperature", request.temperature}, {"num_predict", request.maxTokens}}}};
  if (schema) body["format"] = options.schemaFormat ? schemaForServer(request.responseSchema) : json("json");
  if (!options.keepAlive.empty()) body["keep_alive"] = options.keepAlive;
  return body;
}

std::string OllamaBackend::endpoint() const { return joinUrl(options_.baseUrl, "/api/chat"); }

Result<ChatReply> OllamaBackend::chat(const ChatRequest& request, const CancelFlag* cancel) {
  const auto started = std::chrono::steady_clock::now();
  const json body = ollamaRequestBody(request, options_);
  HttpRequest http;
  http.url = endpoint();
  http.body = body.dump(-1, ' ', false, json::error_handler_t::replace);
  OllamaAnswer answer;
  LineSplitter lines([&](const std::string& line) {
    if (line.find_first_not_of(" \t") == std::string::npos) return true;
    return answer.take(ollamaReplyJson(line), options_.onText);
  });
  if (options_.stream) {
    http.onData = [&lines](const char* data, std::size_t n) { return lines.feed(data, n); };
    http.onRetry = [&] { answer.reset(), lines.reset(); };
  }
  auto response = httpPost(http, options_.http, cancel);
  if (!response) {
    if (response.error().rfind("aborted:", 0) == 0)
      return makeError("unexpected reply: the stream from " + http.url + ": " +
                       (lines.overflowed() ? std::string("a line is longer than the limit") : excerpt(answer.error, 200)));
    return Error{response.error()};
  }
  if (response->status < 200 || response->status >= 300)
    return makeError(describeHttpError(*response, http.url, ""));
  if (options_.stream && response->contentType.find("ndjson") != std::string::npos) {
    if (!lines.finish())
      return makeError("unexpected reply: the stream from " + http.url + ": " + excerpt(answer.error, 200));
  } else {
    answer.reset();
    if (!answer.take(ollamaReplyJson(response->body), nullptr))
      return makeError("unexpected reply: " + http.url + " did not answer with an Ollama chat reply (" +
                       excerpt(answer.error, 120) + "; it begins: '" + excerpt(response->body, 80) + "')");
  }
  if (!answer.done)
    return makeError("network error: the reply from " + http.url + " ended before the answer was complete");
  ChatReply reply;
  reply.backend = name();
  reply.model = answer.model.empty() ? options_.model : answer.model;
  reply.request = body;
  reply.raw = answer.text;
  reply.usage = answer.usage;
  auto check = interpretAnswer(reply.raw, request.responseSchema, "the model '" + reply.model + "' at " + http.url);
  reply.parsed = std::move(check.parsed);
  reply.answerError = std::move(check.error);
  if (!reply.answerError.empty() && answer.doneReason == "length")
    reply.answerError += " (the answer was cut off at the token limit of " + std::to_string(request.maxTokens) + ")";
  reply.latencyMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  return reply;
}

}  // namespace gw::models
