#include "models/stream_parsers.h"

namespace gw::models {

bool LineSplitter::emitLine() {
  std::string line;
  line.swap(line_);
  return onLine_(line);
}

bool LineSplitter::feed(const char* data, std::size_t size) {
  for (std::size_t i = 0; i < size; ++i) {
    const char c = data[i];
    if (pendingCr_) {
      pendingCr_ = false;
      if (c == '\n') continue;
    }
    if (c == '\n' || c == '\r') {
      pendingCr_ = c == '\r';
      if (!emitLine()) return false;
      continue;
    }
    if (line_.size() >= maxLine_) {
      overflowed_ = true;
      return false;
    }
    line_ += c;
  }
  return true;
}

bool LineSplitter::finish() {
  if (line_.empty()) return true;
  return emitLine();
}

SseParser::SseParser(EventHandler onEvent)
    : onEvent_(std::move(onEvent)), lines_([this](const std::string& line) { return onLine(line); }) {}

bool SseParser::onLine(const std::string& line) {
  if (line.empty()) {
    if (!hasData_) {
      event_.clear();
      return true;
    }
    const std::string event = event_.empty() ? "message" : event_;
    std::string data;
    data.swap(data_);
    event_.clear();
    hasData_ = false;
    return onEvent_(event, data);
  }
  if (line.front() == ':') return true;
  const auto colon = line.find(':');
  const std::string field = line.substr(0, colon);
  std::string value = colon == std::string::npos ? std::string() : line.substr(colon + 1);
  if (!value.empty() && value.front() == ' ') value.erase(0, 1);
  if (field == "data") {
    if (hasData_) data_ += '\n';
    data_ += value;
    hasData_ = true;
  } else if (field == "event") {
    event_ = value;
  }
  return true;
}

bool SseParser::finish() {
  if (!lines_.finish()) return false;
  if (!hasData_) return true;
  return onLine("");
}

}  // namespace gw::models
