#include "models/session.h"

#include "core/files.h"
#include "core/json_limits.h"
#include "models/answer.h"
#include "models/json_schema.h"
#include "core/encoding.h"
#include "models/reply_fields.h"

#include <cstdio>
#include <filesystem>
#include <set>

using nlohmann::json;

namespace gw::models {

namespace {

constexpr const char* kFormat = "groundwork-session";
constexpr int kVersion = 1;
constexpr std::uint64_t kMaxSessionBytes = 1024ull * 1024 * 1024;

std::string fnv1a64(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

std::string lineDifference(const std::string& a, const std::string& b, const std::string& path) {
  std::size_t line = 1, start = 0, i = 0;
  while (i < a.size() && i < b.size() && a[i] == b[i]) {
    if (a[i] == '\n') ++line, start = i + 1;
    ++i;
  }
  auto lineAt = [&](const std::string& s) { return excerpt(s.substr(start, s.find('\n', start) - start), 80); };
  return "at " + (path.empty() ? std::string("(root)") : path) + " line " + std::to_string(line) + ": recorded '" +
         lineAt(a) + "' but now '" + lineAt(b) + "'";
}

}  // namespace

json summarizeChatRequest(const ChatRequest& request) {
  json images = json::array();
  for (const auto& image : request.images)
    images.push_back({{"mime_type", image.mimeType}, {"bytes", image.bytes.size()}, {"fnv1a64", fnv1a64(image.bytes)}});
  return {{"system", request.system},
          {"user", request.user},
          {"images", images},
          {"response_schema", request.responseSchema},
          {"schema_name", request.schemaName},
          {"temperature", request.temperature},
          {"max_tokens", request.maxTokens},
          {"context", request.context}};
}

std::string firstDifference(const json& recorded, const json& now, const std::string& path) {
  const std::string where = path.empty() ? std::string("(root)") : path;
  if (recorded.type() != now.type() && !(recorded.is_number() && now.is_number()))
    return "at " + where + ": recorded a " + std::string(recorded.type_name()) + " but now a " + now.type_name();
  if (recorded.is_object()) {
    std::set<std::string> keys;
    for (auto it = recorded.begin(); it != recorded.end(); ++it) keys.insert(it.key());
    for (auto it = now.begin(); it != now.end(); ++it) keys.insert(it.key());
    for (const auto& key : keys) {
      const std::string child = path + "/" + jsonPointerToken(key);
      if (!recorded.contains(key)) return "at " + child + ": not in the recording";
      if (!now.contains(key)) return "at " + child + ": recorded but missing now";
      auto diff = firstDifference(recorded[key], now[key], child);
      if (!diff.empty()) return diff;
    }
    return {};
  }
  if (recorded.is_array()) {
    for (std::size_t i = 0; i < recorded.size() && i < now.size(); ++i) {
      auto diff = firstDifference(recorded[i], now[i], path + "/" + std::to_string(i));
      if (!diff.empty()) return diff;
    }
    if (recorded.size() != now.size())
      return "at " + where + ": recorded " + std::to_string(recorded.size()) + " items but now " +
             std::to_string(now.size());
    return {};
  }
  if (recorded == now) return {};
  if (recorded.is_string()) return lineDifference(recorded.get<std::string>(), now.get<std::string>(), path);
  return "at " + where + ": recorded " + excerpt(dumpLenient(recorded), 60) + " but now " + excerpt(dumpLenient(now), 60);
}

json recordedCallToJson(const RecordedCall& call) {
  const ChatReply& r = call.reply;
  json j = {{"backend", r.backend},
            {"model", r.model},
            {"chat_request", call.chatRequest},
            {"request", r.request},
            {"parsed", r.parsed},
            {"answer_error", r.answerError},
            {"latency_ms", r.latencyMs},
            {"usage", {{"prompt_tokens", r.usage.promptTokens}, {"completion_tokens", r.usage.completionTokens}}}};
  if (isValidUtf8(r.raw)) j["raw"] = r.raw;
  else j["raw_base64"] = base64Encode(r.raw);  // JSON strings cannot carry arbitrary bytes
  if (!call.error.empty()) j["error"] = call.error;
  return j;
}

// Every field read with its type checked: a recording edited by hand into other types is an
// error naming the field, never an exception.
Result<RecordedCall> recordedCallFromJson(const json& j, const std::string& where) {
  if (!j.is_object()) return makeError(where + ": a call must be an object");
  RecordedCall call;
  ChatReply& r = call.reply;
  ReplyFields f;
  const auto backend = f.text(j, "backend", "backend");
  const auto model = f.text(j, "model", "model");
  if (f.ok() && (!backend || !model || !j.contains("chat_request")))
    return makeError(where + ": a call needs \"backend\", \"model\" and \"chat_request\"");
  r.backend = backend.value_or("");
  r.model = model.value_or("");
  if (j.contains("chat_request")) call.chatRequest = j["chat_request"];
  r.request = j.value("request", json());
  r.parsed = j.value("parsed", json());
  r.answerError = f.text(j, "answer_error", "answer_error").value_or("");
  if (const auto it = j.find("latency_ms"); it != j.end() && !it->is_null()) {
    if (it->is_number()) r.latencyMs = it->get<double>();
    else f.wrongType("latency_ms", *it, "a number");
  }
  if (const json* usage = f.object(j, "usage", "usage")) {
    r.usage.promptTokens = f.count(*usage, "prompt_tokens", "usage.prompt_tokens").value_or(0);
    r.usage.completionTokens = f.count(*usage, "completion_tokens", "usage.completion_tokens").value_or(0);
  }
  call.error = f.text(j, "error", "error").value_or("");
  const auto encoded = f.text(j, "raw_base64", "raw_base64");
  const auto raw = f.text(j, "raw", "raw");
  if (!f.ok()) return makeError(where + ": " + f.problem());
  if (encoded) {
    auto bytes = base64Decode(*encoded);
    if (!bytes) return makeError(where + ": raw_base64 is not base64");
    r.raw = std::move(*bytes);
  } else {
    r.raw = raw.value_or("");
  }
  return call;
}

Result<std::vector<RecordedCall>> loadSession(const std::string& path) {
  auto text = readFile(path, kMaxSessionBytes);
  if (!text) return Error{text.error()};
  auto parsed = parseJsonBounded(*text, path, 256);  // recordings hold request bodies and schemas
  if (!parsed && parsed.error().find("nested more than") != std::string::npos) return Error{parsed.error()};
  const json doc = parsed ? std::move(parsed).value() : json();
  if (!doc.is_object()) return makeError(path + ": not a JSON session file");
  if (doc.value("format", "") != kFormat) return makeError(path + ": not a Groundwork session (format is not '" + std::string(kFormat) + "')");
  if (doc.value("version", 0) != kVersion)
    return makeError(path + ": session version " + dumpLenient(doc.value("version", json(0))) + " is not supported");
  const auto calls = doc.find("calls");
  if (calls == doc.end() || !calls->is_array()) return makeError(path + ": no 'calls' list");
  std::vector<RecordedCall> out;
  for (std::size_t i = 0; i < calls->size(); ++i) {
    auto call = recordedCallFromJson((*calls)[i], path + " call " + std::to_string(i + 1));
    if (!call) return Error{call.error()};
    out.push_back(std::move(call.value()));
  }
  return out;
}

Status saveSession(const std::string& path, const std::vector<RecordedCall>& calls) {
  json doc = {{"format", kFormat}, {"version", kVersion}, {"calls", json::array()}};
  for (const auto& call : calls) doc["calls"].push_back(recordedCallToJson(call));
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty())
    if (auto st = ensureDirectory(parent.string()); !st) return st;
  return writeFile(path, doc.dump(1, ' ', false, json::error_handler_t::replace) + "\n");
}

Result<std::unique_ptr<RecordingBackend>> RecordingBackend::create(std::unique_ptr<ModelBackend> inner,
                                                                   std::string path, bool append) {
  if (!inner) return makeError("nothing to record: no backend given");
  std::vector<RecordedCall> calls;
  std::error_code ec;
  if (append && std::filesystem::exists(path, ec)) {
    auto loaded = loadSession(path);
    if (!loaded) return Error{loaded.error()};
    calls = std::move(loaded.value());
  }
  if (auto st = saveSession(path, calls); !st) return Error{st.error()};
  return std::unique_ptr<RecordingBackend>(new RecordingBackend(std::move(inner), std::move(path), std::move(calls)));
}

std::size_t RecordingBackend::callCount() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return calls_.size();
}

Result<ChatReply> RecordingBackend::chat(const ChatRequest& request, const CancelFlag* cancel) {
  auto reply = inner_->chat(request, cancel);
  RecordedCall call;
  call.chatRequest = summarizeChatRequest(request);
  if (reply) {
    call.reply = reply.value();
  } else {
    call.reply.backend = inner_->name();
    call.reply.model = inner_->model();
    call.error = reply.error();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  calls_.push_back(std::move(call));
  if (auto st = saveSession(path_, calls_); !st) return makeError("recording the session failed: " + st.error());
  return reply;
}

Result<std::unique_ptr<ReplayBackend>> ReplayBackend::open(const std::string& path, ReplayOptions options) {
  auto calls = loadSession(path);
  if (!calls) return Error{calls.error()};
  if (calls->empty()) return makeError(path + ": the session has no calls to replay");
  return std::unique_ptr<ReplayBackend>(new ReplayBackend(path, std::move(calls.value()), options));
}

std::string ReplayBackend::model() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return calls_[std::min(next_, calls_.size() - 1)].reply.model;
}

std::size_t ReplayBackend::remaining() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return calls_.size() - next_;
}

std::vector<std::string> ReplayBackend::mismatches() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return mismatches_;
}

Result<ChatReply> ReplayBackend::chat(const ChatRequest& request, const CancelFlag* cancel) {
  if (cancel && cancel->load()) return makeError("cancelled: the replay was cancelled");
  std::lock_guard<std::mutex> lock(mutex_);
  const std::string where = path_ + " call " + std::to_string(next_ + 1);
  if (next_ >= calls_.size())
    return makeError("replay " + path_ + ": the recording has " + std::to_string(calls_.size()) +
                     " calls; call " + std::to_string(next_ + 1) + " was not recorded");
  const RecordedCall& call = calls_[next_];
  const std::string diff = firstDifference(call.chatRequest, summarizeChatRequest(request));
  if (!diff.empty()) {
    const std::string message = "replay " + where + ": the request differs from the recorded one " + diff;
    if (options_.strict) return makeError(message);
    mismatches_.push_back(message);
  }
  ++next_;
  if (!call.error.empty()) return makeError(call.error);
  ChatReply reply = call.reply;
  reply.backend = name();
  return reply;
}

}  // namespace gw::models
