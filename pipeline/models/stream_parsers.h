// Incremental parsers for streamed model replies: server-sent events (OpenAI-compatible
// `stream: true`) and line-delimited JSON (Ollama). Bytes may arrive split anywhere, even inside a
// line ending or a multi-byte character; a parser only acts on complete lines.
#pragma once

#include <cstddef>
#include <functional>
#include <string>

namespace gw::models {

// Splits a byte stream into lines ending in "\n", "\r\n" or "\r". Refuses (returns false from
// feed) once a single line grows beyond `maxLineBytes`.
class LineSplitter {
 public:
  using LineHandler = std::function<bool(const std::string& line)>;  // false stops the stream
  explicit LineSplitter(LineHandler onLine, std::size_t maxLineBytes = 4u << 20)
      : onLine_(std::move(onLine)), maxLine_(maxLineBytes) {}
  bool feed(const char* data, std::size_t size);
  bool finish();  // delivers a last line that had no line ending
  bool overflowed() const { return overflowed_; }
  void reset() { line_.clear(), pendingCr_ = false, overflowed_ = false; }

 private:
  bool emitLine();  // not emit(): Qt defines that word as a macro
  LineHandler onLine_;
  std::size_t maxLine_;
  std::string line_;
  bool pendingCr_ = false;  // a '\r' ended the last line; a following '\n' belongs to it
  bool overflowed_ = false;
};

// Server-sent events (the WHATWG event-stream format): "data:" lines joined with "\n" until a
// blank line dispatches the event; comments (":") and other fields are skipped.
class SseParser {
 public:
  using EventHandler = std::function<bool(const std::string& event, const std::string& data)>;
  explicit SseParser(EventHandler onEvent);
  SseParser(const SseParser&) = delete;  // its line splitter calls back into this object
  SseParser& operator=(const SseParser&) = delete;
  bool feed(const char* data, std::size_t size) { return lines_.feed(data, size); }
  bool finish();  // dispatches an event the stream ended without a blank line after
  bool overflowed() const { return lines_.overflowed(); }
  void reset() { lines_.reset(), event_.clear(), data_.clear(), hasData_ = false; }

 private:
  bool onLine(const std::string& line);
  EventHandler onEvent_;
  LineSplitter lines_;
  std::string event_, data_;
  bool hasData_ = false;
};

}  // namespace gw::models
