// Ollama's /api/chat replies as the backend reads them: a whole reply object (stream: false) and
// the same bytes as an NDJSON stream, each line one chunk (LineSplitter into OllamaAnswer::take,
// with a small line limit as well as the backend's), fed in two parts cut where the first byte
// says. The streamed text handed on must be the text collected.
#include "fuzz_support.h"
#include "models/reply_parsers.h"
#include "models/stream_parsers.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  gw::fuzz::Bytes in(data, size);
  const std::size_t cut = in.byte();
  const std::string body = in.rest();
  gw::models::OllamaAnswer whole;
  (void)whole.take(gw::models::ollamaReplyJson(body), nullptr);

  for (std::size_t limit : {std::size_t(4) << 20, std::size_t(64)}) {
    gw::models::OllamaAnswer answer;
    std::string streamed;
    const auto onText = [&streamed](const std::string& piece) { streamed += piece; };
    gw::models::LineSplitter lines(
        [&](const std::string& line) {
          if (line.find_first_not_of(" \t") == std::string::npos) return true;
          return answer.take(gw::models::ollamaReplyJson(line), onText);
        },
        limit);
    const std::size_t first = cut < body.size() ? cut : body.size();
    if (lines.feed(body.data(), first) && lines.feed(body.data() + first, body.size() - first)) (void)lines.finish();
    if (streamed != answer.text) __builtin_trap();
  }
  return 0;
}
