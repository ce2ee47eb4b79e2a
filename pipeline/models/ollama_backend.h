// The Ollama native client: POST {base}/api/chat with images as raw base64, the answer's JSON
// Schema in "format", and either one JSON reply (stream: false) or line-delimited JSON chunks.
#pragma once

#include "models/backend.h"
#include "models/http_client.h"

#include <functional>

namespace gw::models {

struct OllamaOptions {
  std::string baseUrl;  // e.g. http://127.0.0.1:11434 (no /api)
  std::string model;
  bool stream = false;
  // Ollama 0.5 and later constrain the answer to a schema given in "format"; older servers only
  // know "json", so false sends "json" and puts the schema into the system prompt instead.
  bool schemaFormat = true;
  std::string keepAlive;  // e.g. "10m"; empty leaves the server's default
  HttpOptions http;
  std::function<void(const std::string& text)> onText;
};

// An empty baseUrl comes from OLLAMA_HOST ("host:port" or a URL), else http://127.0.0.1:11434.
OllamaOptions withOllamaEnvironment(OllamaOptions options);

nlohmann::json ollamaRequestBody(const ChatRequest& request, const OllamaOptions& options);

class OllamaBackend : public ModelBackend {
 public:
  explicit OllamaBackend(OllamaOptions options) : options_(std::move(options)) {}
  std::string name() const override { return "ollama"; }
  std::string model() const override { return options_.model; }
  Result<ChatReply> chat(const ChatRequest& request, const CancelFlag* cancel = nullptr) override;
  std::string endpoint() const;

 private:
  OllamaOptions options_;
};

}  // namespace gw::models
