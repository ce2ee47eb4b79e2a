// The line splitter under Ollama's line-delimited JSON, on a byte stream cut into chunks
// anywhere: the lines must not depend on where the cuts fall (CR, LF and CRLF split across
// chunks), a line longer than the limit stops it the same way, and each line is read as JSON.
#include "models/stream_parsers.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace {

struct LineRun {
  std::vector<std::string> lines;
  bool ok = true;
  bool overflowed = false;
};

LineRun splitLines(const std::string& stream, const std::vector<std::size_t>& cuts, std::size_t maxLine,
          std::size_t stopAfter) {
  LineRun run;
  gw::models::LineSplitter splitter(
      [&](const std::string& line) {
        run.lines.push_back(line);
        return run.lines.size() < stopAfter;
      },
      maxLine);
  std::size_t at = 0, k = 0;
  while (run.ok && at < stream.size()) {
    const std::size_t n = cuts.empty() ? stream.size() : std::min(cuts[k++ % cuts.size()], stream.size() - at);
    run.ok = splitter.feed(stream.data() + at, n);
    at += n;
  }
  if (run.ok) run.ok = splitter.finish();
  run.overflowed = splitter.overflowed();
  return run;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 3) return 0;
  // Byte 0: lines taken before the consumer stops (0: all); byte 1: the line limit (0: 4 MiB);
  // byte 2: how many of the next bytes give chunk sizes 1..16.
  const std::size_t stopAfter = data[0] == 0 ? SIZE_MAX : data[0];
  const std::size_t maxLine = data[1] == 0 ? (4u << 20) : data[1];
  const std::size_t cutBytes = std::min<std::size_t>(data[2] % 9, size - 3);
  std::vector<std::size_t> cuts;
  for (std::size_t i = 0; i < cutBytes; ++i) cuts.push_back(1 + (data[3 + i] & 0x0f));
  const std::string stream(reinterpret_cast<const char*>(data + 3 + cutBytes), size - 3 - cutBytes);

  const LineRun whole = splitLines(stream, {}, maxLine, stopAfter);
  const LineRun chunked = splitLines(stream, cuts.empty() ? std::vector<std::size_t>{1} : cuts, maxLine, stopAfter);
  if (whole.lines != chunked.lines || whole.ok != chunked.ok || whole.overflowed != chunked.overflowed)
    __builtin_trap();
  std::string text;
  for (const auto& line : whole.lines) {
    if (line.find('\n') != std::string::npos || line.find('\r') != std::string::npos) __builtin_trap();
    if (line.size() > maxLine) __builtin_trap();
    const auto chunk = nlohmann::json::parse(line, nullptr, false);
    if (chunk.is_object() && chunk.contains("message") && chunk["message"].is_object()) {
      const auto& content = chunk["message"].value("content", nlohmann::json());
      if (content.is_string()) text += content.get<std::string>();
    }
  }
  return 0;
}
