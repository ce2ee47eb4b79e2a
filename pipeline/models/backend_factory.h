// Makes a ModelBackend from plain settings (command line, GUI settings): one place that knows the
// backend kinds, their defaults and environment variables, and the record/replay wrappers.
#pragma once

#include "models/backend.h"
#include "models/openai_backend.h"

#include <functional>
#include <memory>

namespace gw::models {

struct BackendConfig {
  std::string kind = "offline";  // "openai", "ollama", "offline" or "replay"
  std::string baseUrl;           // empty: OPENAI_BASE_URL / OLLAMA_HOST / the default
  std::string model;
  std::string apiKey;            // empty: OPENAI_API_KEY (openai only)
  double timeoutS = 300;
  double connectTimeoutS = 10;
  int maxAttempts = 4;
  bool stream = false;
  StructuredOutput structured = StructuredOutput::Auto;
  std::string replayPath;        // kind "replay": the session to answer from
  bool replayStrict = true;
  std::string recordPath;        // non-empty: every call is recorded into this session file
  bool recordAppend = false;
  std::function<void(const std::string& text)> onText;  // streamed text, HTTP backends only
};

// The kinds makeBackend() knows, for usage messages.
const char* backendKinds();

Result<std::unique_ptr<ModelBackend>> makeBackend(const BackendConfig& config);

}  // namespace gw::models
