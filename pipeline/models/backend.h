// ModelBackend: one chat exchange with a vision-language or small language model, however it is
// served (OpenAI-compatible HTTP, Ollama, the built-in offline planner, a recorded replay).
// The supervision loop and the GUI talk to models only through this interface.
#pragma once

#include "core/result.h"

#include <nlohmann/json.hpp>

#include <atomic>
#include <string>
#include <vector>

namespace gw::models {

// Set from any thread (the GUI's Cancel); a backend checks it while it waits.
using CancelFlag = std::atomic<bool>;

struct ChatImage {
  std::string mimeType = "image/png";
  std::string bytes;  // the encoded image file, not base64
};

struct ChatRequest {
  std::string system;                   // system prompt text
  std::string user;                     // the filled template
  std::vector<ChatImage> images;        // the annotated image(s)
  nlohmann::json responseSchema;        // JSON Schema of the expected answer; null for free text
  std::string schemaName;               // a name for the schema (json_schema.name)
  double temperature = 0.0;
  int maxTokens = 2048;
  // Structured inputs (task, scene objects, strategy, history) for backends that are not
  // language models, such as the offline planner. HTTP backends ignore it.
  nlohmann::json context;
};

struct Usage {
  int promptTokens = 0;
  int completionTokens = 0;
};

struct ChatReply {
  std::string backend;       // "openai", "ollama", "offline", "replay"
  std::string model;
  nlohmann::json request;    // the request body as sent, never containing the API key
  std::string raw;           // the model's answer text, exactly as received
  nlohmann::json parsed;     // the JSON object extracted from raw; null when none was found
  double latencyMs = 0;
  Usage usage;
  // Empty when the answer is usable. Otherwise why it is not: "unparsable answer: ..." (no JSON
  // object in raw) or "schema violation: ..." (parsed does not match request.responseSchema).
  // The exchange itself succeeded, so raw and parsed stay available to show or to feed back.
  std::string answerError;
  bool answerValid() const { return answerError.empty(); }
};

class ModelBackend {
 public:
  virtual ~ModelBackend() = default;
  virtual std::string name() const = 0;
  virtual std::string model() const = 0;
  // Errors carry a message a user understands (network, HTTP status, unparsable answer, ...).
  virtual Result<ChatReply> chat(const ChatRequest& request, const CancelFlag* cancel = nullptr) = 0;
};

}  // namespace gw::models
