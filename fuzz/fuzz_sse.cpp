// The server-sent events parser on a byte stream cut into chunks anywhere: the events must not
// depend on where the cuts fall, and each event's data is then read as a JSON chunk.
#include "models/stream_parsers.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace {

using SseEvents = std::vector<std::pair<std::string, std::string>>;

struct SseRun {
  SseEvents events;
  bool ok = true;
  bool overflowed = false;
};

// Chunk sizes come from `cuts`, cycling; empty means one chunk.
SseRun parseSse(const std::string& stream, const std::vector<std::size_t>& cuts, std::size_t stopAfter) {
  SseRun run;
  gw::models::SseParser parser([&](const std::string& event, const std::string& data) {
    run.events.emplace_back(event, data);
    return run.events.size() < stopAfter;
  });
  std::size_t at = 0, k = 0;
  while (run.ok && at < stream.size()) {
    const std::size_t n = cuts.empty() ? stream.size() : std::min(cuts[k++ % cuts.size()], stream.size() - at);
    run.ok = parser.feed(stream.data() + at, n);
    at += n;
  }
  if (run.ok) run.ok = parser.finish();
  run.overflowed = parser.overflowed();
  return run;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  // Byte 0: how many events the consumer takes before it stops the stream (0: all).
  // Byte 1: chunk sizes 1..16, taken from the low nibbles of the following bytes.
  const std::size_t stopAfter = data[0] == 0 ? SIZE_MAX : data[0];
  const std::size_t cutBytes = std::min<std::size_t>(data[1] % 9, size - 2);
  std::vector<std::size_t> cuts;
  for (std::size_t i = 0; i < cutBytes; ++i) cuts.push_back(1 + (data[2 + i] & 0x0f));
  const std::string stream(reinterpret_cast<const char*>(data + 2 + cutBytes), size - 2 - cutBytes);

  const SseRun whole = parseSse(stream, {}, stopAfter);
  const SseRun chunked = parseSse(stream, cuts.empty() ? std::vector<std::size_t>{1} : cuts, stopAfter);
  if (whole.events != chunked.events || whole.ok != chunked.ok || whole.overflowed != chunked.overflowed)
    __builtin_trap();
  for (const auto& [event, payload] : whole.events) {
    if (payload == "[DONE]") continue;
    const auto chunk = nlohmann::json::parse(payload, nullptr, false);
    if (!chunk.is_discarded()) (void)chunk.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  }
  return 0;
}
