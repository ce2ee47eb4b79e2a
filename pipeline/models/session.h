// Recorded sessions: every model call of a session written to one JSON file (backend, model,
// request without the key, raw reply, parsed value, latency, tokens), and a replay backend that
// answers the same calls again, in order and byte for byte, without the server.
#pragma once

#include "models/backend.h"

#include <memory>
#include <mutex>
#include <vector>

namespace gw::models {

// One call as recorded. `error` is set for a call that failed (its Result's message).
struct RecordedCall {
  nlohmann::json chatRequest;  // summary of the ChatRequest (texts, schema, image sizes and hashes)
  ChatReply reply;
  std::string error;
};

// The backend-independent picture of a request that replay compares: prompt texts, schema,
// sampling settings, context, and each image's type, size and FNV-1a hash.
nlohmann::json summarizeChatRequest(const ChatRequest& request);

nlohmann::json recordedCallToJson(const RecordedCall& call);
Result<RecordedCall> recordedCallFromJson(const nlohmann::json& j, const std::string& where);

Result<std::vector<RecordedCall>> loadSession(const std::string& path);
Status saveSession(const std::string& path, const std::vector<RecordedCall>& calls);

// Wraps a backend and appends each call to `path` (rewritten atomically after every call, so a
// crash keeps the calls made so far). Thread-safe.
class RecordingBackend : public ModelBackend {
 public:
  // `append` keeps the calls already in an existing file; otherwise the session starts empty.
  static Result<std::unique_ptr<RecordingBackend>> create(std::unique_ptr<ModelBackend> inner, std::string path,
                                                          bool append = false);
  std::string name() const override { return inner_->name(); }
  std::string model() const override { return inner_->model(); }
  Result<ChatReply> chat(const ChatRequest& request, const CancelFlag* cancel = nullptr) override;
  std::size_t callCount() const;

 private:
  RecordingBackend(std::unique_ptr<ModelBackend> inner, std::string path, std::vector<RecordedCall> calls)
      : inner_(std::move(inner)), path_(std::move(path)), calls_(std::move(calls)) {}
  std::unique_ptr<ModelBackend> inner_;
  std::string path_;
  mutable std::mutex mutex_;
  std::vector<RecordedCall> calls_;
};

struct ReplayOptions {
  // A request that differs from the recorded one fails the call; when false the recorded reply
  // is returned anyway and the difference is kept in mismatches().
  bool strict = true;
};

class ReplayBackend : public ModelBackend {
 public:
  static Result<std::unique_ptr<ReplayBackend>> open(const std::string& path, ReplayOptions options = {});
  std::string name() const override { return "replay"; }
  std::string model() const override;
  Result<ChatReply> chat(const ChatRequest& request, const CancelFlag* cancel = nullptr) override;
  std::size_t remaining() const;
  std::vector<std::string> mismatches() const;

 private:
  ReplayBackend(std::string path, std::vector<RecordedCall> calls, ReplayOptions options)
      : path_(std::move(path)), calls_(std::move(calls)), options_(options) {}
  std::string path_;
  std::vector<RecordedCall> calls_;
  ReplayOptions options_;
  mutable std::mutex mutex_;
  std::size_t next_ = 0;
  std::vector<std::string> mismatches_;
};

// Where two JSON values first differ, as "at /user: recorded '...' but now '...'"; empty when equal.
std::string firstDifference(const nlohmann::json& recorded, const nlohmann::json& now, const std::string& path = "");

}  // namespace gw::models
