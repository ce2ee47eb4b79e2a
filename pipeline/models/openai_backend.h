// The OpenAI-compatible chat-completions client: POST {base}/chat/completions as spoken by OpenAI,
// vLLM, llama.cpp's llama-server, Ollama's /v1 and other compatible hosts, with image parts,
// structured output, optional server-sent-event streaming and token usage.
#pragma once

#include "models/backend.h"
#include "models/http_client.h"

#include <atomic>
#include <functional>

namespace gw::models {

// How the answer's JSON Schema reaches the server. Auto sends response_format json_schema and
// falls back to Instruction for good when a server refuses it with HTTP 400.
enum class StructuredOutput { Auto, JsonSchema, JsonObject, Instruction };
Result<StructuredOutput> structuredOutputFromName(const std::string& name);
std::string structuredOutputName(StructuredOutput mode);

struct OpenAiOptions {
  std::string baseUrl;  // without /chat/completions, e.g. https://api.openai.com/v1
  std::string apiKey;   // may stay empty for local servers; sent only in the Authorization header
  std::string model;
  bool stream = false;
  StructuredOutput structured = StructuredOutput::Auto;
  bool strictSchema = false;         // json_schema.strict; the prompts/ schemas allow optional fields
  bool maxCompletionTokens = false;  // send max_completion_tokens (newer OpenAI models) not max_tokens
  std::string imageDetail;           // "", "low", "high" or "auto"
  HttpOptions http;
  std::function<void(const std::string& text)> onText;  // streamed answer text as it arrives
};

// Empty baseUrl / apiKey are taken from OPENAI_BASE_URL / OPENAI_API_KEY; the base URL then
// defaults to https://api.openai.com/v1.
OpenAiOptions withOpenAiEnvironment(OpenAiOptions options);

// The request body for `mode` (never Auto), exactly as sent. It never holds the API key.
nlohmann::json openAiRequestBody(const ChatRequest& request, const OpenAiOptions& options,
                                 StructuredOutput mode);

// The instruction appended to the system prompt when the server cannot take a schema itself.
std::string jsonOnlyInstruction(const nlohmann::json& schema);

// "data:image/png;base64,...."
std::string imageDataUrl(const ChatImage& image);

class OpenAiBackend : public ModelBackend {
 public:
  explicit OpenAiBackend(OpenAiOptions options);
  std::string name() const override { return "openai"; }
  std::string model() const override { return options_.model; }
  Result<ChatReply> chat(const ChatRequest& request, const CancelFlag* cancel = nullptr) override;
  // The mode the next call will use (Auto resolves after a server refused json_schema).
  StructuredOutput structuredMode() const { return static_cast<StructuredOutput>(mode_.load()); }
  std::string endpoint() const;

 private:
  Result<ChatReply> exchange(const ChatRequest& request, StructuredOutput mode, const CancelFlag* cancel,
                             HttpResponse* failed);
  OpenAiOptions options_;
  std::atomic<int> mode_;
};

}  // namespace gw::models
