// The readers of model servers' reply bodies, which the backends run on what the HTTP transport
// received: the OpenAI chat-completions envelope (whole, or its chat.completion.chunk stream
// events) and Ollama's /api/chat reply (whole, or one NDJSON line of its stream). Declared here
// so that the fuzz targets (fuzz/fuzz_completion.cpp, fuzz_ollama.cpp) reach the same code.
#pragma once

#include "core/result.h"
#include "models/backend.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <functional>
#include <string>

namespace gw::models {

// A non-streamed chat completion: choices[0].message.content (text or parts), finish_reason,
// model, usage; an "error" member, a refusal or a wrong type is an error naming `url`.
struct Completion {
  std::string text, finishReason, model;
  Usage usage;
};
Result<Completion> parseCompletion(const std::string& body, const std::string& url, const std::string& secret);

// Collects the answer from chat.completion.chunk events (SseParser's events).
struct ChunkCollector {
  std::function<void(const std::string&)> onText;
  std::string secret;  // never shown, even when a server echoes it split over several events
  std::string text, finishReason, model, error;
  Usage usage;
  bool done = false;
  std::size_t shown = 0;  // bytes of `text` passed to onText

  void reset();
  // Passes the text received so far to onText with the key removed. Unless `final`, the last
  // (key length - 1) bytes wait: they could be the start of a key the next event completes.
  void show(bool final);
  bool onEvent(const std::string& event, const std::string& data);
};

// A reply body or line as JSON; one nested deeper than any Ollama reply reads as null.
nlohmann::json ollamaReplyJson(const std::string& text);

// Ollama's answer, from one reply object (stream: false) or the streamed chunks in turn.
struct OllamaAnswer {
  std::string text, model, doneReason, error;
  Usage usage;
  bool done = false;

  void reset();
  bool take(const nlohmann::json& chunk, const std::function<void(const std::string&)>& onText);
};

}  // namespace gw::models
