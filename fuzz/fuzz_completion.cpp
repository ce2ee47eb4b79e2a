// The OpenAI chat-completions envelope, as the backend reads what the server sent: the whole
// response body (parseCompletion: choices[0].message.content as text or parts, refusal,
// finish_reason, model, usage, "error") and the same bytes as a text/event-stream of
// chat.completion.chunk events (SseParser into the chunk collector, with an API key to redact,
// fed in two parts cut where the first byte says). The answer text then goes to the answer reader
// as the backend hands it on.
#include "fuzz_support.h"
#include "models/answer.h"
#include "models/reply_parsers.h"
#include "models/stream_parsers.h"

#include <nlohmann/json.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  gw::fuzz::Bytes in(data, size);
  const std::size_t cut = in.byte();
  const std::string body = in.rest();
  const std::string key = "sk-fuzz-secret";
  auto completion = gw::models::parseCompletion(body, "http://127.0.0.1/v1/chat/completions", key);
  if (completion) (void)gw::models::interpretAnswer(completion->text, nlohmann::json(), "fuzz");

  gw::models::ChunkCollector collector;
  collector.secret = key;
  std::string shown;
  collector.onText = [&shown](const std::string& piece) { shown += piece; };
  gw::models::SseParser sse([&collector](const std::string& e, const std::string& d) { return collector.onEvent(e, d); });
  const std::size_t first = cut < body.size() ? cut : body.size();
  if (sse.feed(body.data(), first) && sse.feed(body.data() + first, body.size() - first)) (void)sse.finish();
  collector.show(true);
  // What was shown never holds the key.
  if (shown.find(key) != std::string::npos) __builtin_trap();
  return 0;
}
