#include "support/scripted_server.h"

#include <nlohmann/json.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstring>

namespace gw::test {

namespace {

double nowMs() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool sendAll(int fd, const std::string& data) {
  std::size_t sent = 0;
  while (sent < data.size()) {
    const ssize_t n = ::send(fd, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return false;
    sent += static_cast<std::size_t>(n);
  }
  return true;
}

// Appends what arrives within 5 s; false when nothing does (or the peer closed).
bool readMore(int fd, std::string& buffer) {
  pollfd p{fd, POLLIN, 0};
  if (::poll(&p, 1, 5000) <= 0) return false;
  char chunk[16384];
  const ssize_t n = ::recv(fd, chunk, sizeof chunk, 0);
  if (n <= 0) return false;
  buffer.append(chunk, static_cast<std::size_t>(n));
  return true;
}

const char* reasonPhrase(int status) {
  switch (status) {
    case 200: return "OK";
    case 400: return "Bad Request";
    case 401: return "Unauthorized";
    case 404: return "Not Found";
    case 413: return "Payload Too Large";
    case 429: return "Too Many Requests";
    case 500: return "Internal Server Error";
    case 502: return "Bad Gateway";
    case 503: return "Service Unavailable";
    default: return "Status";
  }
}

std::string head(const ScriptedReply& r, bool withLength, std::size_t length) {
  std::string h = "HTTP/1.1 " + std::to_string(r.status) + " " + reasonPhrase(r.status) + "\r\n";
  bool hasType = false;
  for (const auto& [name, value] : r.headers) {
    h += name + ": " + value + "\r\n";
    std::string lower = name;
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
    hasType = hasType || lower == "content-type";
  }
  if (!hasType) h += "Content-Type: application/json\r\n";
  if (withLength) h += "Content-Length: " + std::to_string(length) + "\r\n";
  return h + "Connection: close\r\n\r\n";
}

}  // namespace

ScriptedServer::ScriptedServer() {
  fallback_ = jsonReply(500, R"({"error":{"message":"the test script has no reply left"}})");
  startedMs_ = nowMs();
  listenFd_ = ::socket(AF_INET, SOCK_STREAM, 0);
  if (listenFd_ < 0) return;
  int yes = 1;
  ::setsockopt(listenFd_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof addr;
  if (::bind(listenFd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(listenFd_, 16) != 0 ||
      ::getsockname(listenFd_, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    ::close(listenFd_);
    listenFd_ = -1;
    return;
  }
  port_ = ntohs(addr.sin_port);
  thread_ = std::thread([this] { serve(); });
}

ScriptedServer::~ScriptedServer() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (listenFd_ >= 0) ::close(listenFd_);
}

void ScriptedServer::push(ScriptedReply reply) {
  std::lock_guard<std::mutex> lock(mutex_);
  script_.push_back(std::move(reply));
}

void ScriptedServer::setFallback(ScriptedReply reply) {
  std::lock_guard<std::mutex> lock(mutex_);
  fallback_ = std::move(reply);
}

std::vector<ReceivedRequest> ScriptedServer::requests() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return requests_;
}

std::size_t ScriptedServer::requestCount() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return requests_.size();
}

std::size_t ScriptedServer::pending() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return script_.size();
}

ScriptedReply ScriptedServer::next() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (script_.empty()) return fallback_;
  ScriptedReply r = std::move(script_.front());
  script_.pop_front();
  return r;
}

void ScriptedServer::serve() {
  while (!stop_) {
    pollfd p{listenFd_, POLLIN, 0};
    if (::poll(&p, 1, 20) <= 0) continue;
    const int fd = ::accept(listenFd_, nullptr, nullptr);
    if (fd < 0) continue;
    int yes = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
    handle(fd);
    ::close(fd);
  }
}

namespace {

bool readRequest(int fd, ReceivedRequest& req) {
  std::string buffer;
  std::size_t headerEnd;
  while ((headerEnd = buffer.find("\r\n\r\n")) == std::string::npos)
    if (!readMore(fd, buffer)) return false;
  std::size_t lineEnd = buffer.find("\r\n");
  const std::string requestLine = buffer.substr(0, lineEnd);
  req.method = requestLine.substr(0, requestLine.find(' '));
  const auto pathStart = requestLine.find(' ') + 1;
  req.path = requestLine.substr(pathStart, requestLine.find(' ', pathStart) - pathStart);
  for (std::size_t pos = lineEnd + 2; pos < headerEnd;) {
    const auto end = buffer.find("\r\n", pos);
    const std::string line = buffer.substr(pos, end - pos);
    const auto colon = line.find(':');
    if (colon != std::string::npos) {
      std::string name = line.substr(0, colon);
      std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
      std::string value = line.substr(colon + 1);
      value.erase(0, value.find_first_not_of(' '));
      req.headers[name] = value;
    }
    pos = end + 2;
  }
  if (req.headers.count("expect")) sendAll(fd, "HTTP/1.1 100 Continue\r\n\r\n");
  const std::size_t length = req.headers.count("content-length") ? std::stoul(req.headers["content-length"]) : 0;
  req.body = buffer.substr(headerEnd + 4);
  while (req.body.size() < length) {
    std::string more;
    if (!readMore(fd, more)) break;
    req.body += more;
  }
  return true;
}

}  // namespace

void ScriptedServer::handle(int fd) {
  ReceivedRequest req;
  if (!readRequest(fd, req)) return;
  req.atMs = nowMs() - startedMs_;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    requests_.push_back(req);
  }
  reply(fd, next());
}

void ScriptedServer::reply(int fd, const ScriptedReply& r) {
  switch (r.kind) {
    case ScriptedReply::Kind::Hang: {
      const double until = nowMs() + r.hangMs;
      char sink[4096];
      while (!stop_ && nowMs() < until) {
        pollfd p{fd, POLLIN, 0};
        if (::poll(&p, 1, 20) > 0 && ::recv(fd, sink, sizeof sink, 0) <= 0) break;  // the client gave up
      }
      return;
    }
    case ScriptedReply::Kind::Reset: {
      linger hard{1, 0};  // close() then sends RST instead of FIN
      ::setsockopt(fd, SOL_SOCKET, SO_LINGER, &hard, sizeof hard);
      return;
    }
    case ScriptedReply::Kind::Truncate:
      sendAll(fd, head(r, true, r.body.size()) + r.body.substr(0, r.truncateAt));
      if (r.resetAtCut) {
        linger hard{1, 0};
        ::setsockopt(fd, SOL_SOCKET, SO_LINGER, &hard, sizeof hard);
      }
      return;
    case ScriptedReply::Kind::Respond:
      break;
  }
  if (r.splits.empty()) {
    sendAll(fd, head(r, true, r.body.size()) + r.body);
  } else {
    if (!sendAll(fd, head(r, false, 0))) return;
    std::size_t from = 0;
    std::vector<std::size_t> cuts = r.splits;
    cuts.push_back(r.body.size());
    for (std::size_t cut : cuts) {
      cut = std::min(cut, r.body.size());
      if (cut <= from) continue;
      if (!sendAll(fd, r.body.substr(from, cut - from))) return;
      from = cut;
      if (r.pauseMs > 0) std::this_thread::sleep_for(std::chrono::milliseconds(r.pauseMs));
    }
  }
  ::shutdown(fd, SHUT_WR);
  char sink[256];
  pollfd p{fd, POLLIN, 0};
  if (::poll(&p, 1, 200) > 0) (void)::recv(fd, sink, sizeof sink, 0);  // let the client close first
}

ScriptedReply jsonReply(int status, const std::string& body, std::vector<std::pair<std::string, std::string>> headers) {
  ScriptedReply r;
  r.status = status;
  r.body = body;
  r.headers = std::move(headers);
  return r;
}

std::string openAiCompletion(const std::string& content, int promptTokens, int completionTokens,
                             const std::string& finishReason) {
  nlohmann::json j = {
      {"id", "chatcmpl-test"},
      {"object", "chat.completion"},
      {"created", 1700000000},
      {"model", "test-vlm"},
      {"choices", {{{"index", 0}, {"message", {{"role", "assistant"}, {"content", content}}}, {"finish_reason", finishReason}}}},
      {"usage", {{"prompt_tokens", promptTokens}, {"completion_tokens", completionTokens}, {"total_tokens", promptTokens + completionTokens}}}};
  return j.dump();
}

std::string openAiStream(const std::vector<std::string>& pieces, int promptTokens, int completionTokens) {
  std::string body = ": a comment line the client must skip\n\n";
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    nlohmann::json delta = {{"content", pieces[i]}};
    if (i == 0) delta["role"] = "assistant";
    nlohmann::json chunk = {{"id", "chatcmpl-test"}, {"object", "chat.completion.chunk"}, {"model", "test-vlm"},
                            {"choices", {{{"index", 0}, {"delta", delta}, {"finish_reason", nullptr}}}}};
    body += "data: " + chunk.dump() + "\r\n\r\n";
  }
  nlohmann::json last = {{"id", "chatcmpl-test"}, {"object", "chat.completion.chunk"}, {"model", "test-vlm"},
                         {"choices", {{{"index", 0}, {"delta", nlohmann::json::object()}, {"finish_reason", "stop"}}}}};
  body += "data: " + last.dump() + "\n\n";
  nlohmann::json usage = {{"id", "chatcmpl-test"}, {"object", "chat.completion.chunk"}, {"model", "test-vlm"},
                          {"choices", nlohmann::json::array()},
                          {"usage", {{"prompt_tokens", promptTokens}, {"completion_tokens", completionTokens}}}};
  body += "data: " + usage.dump() + "\n\n";
  return body + "data: [DONE]\n\n";
}

std::string ollamaChat(const std::string& content, int promptTokens, int completionTokens) {
  return nlohmann::json({{"model", "test-llava"},
                         {"created_at", "2024-01-01T00:00:00Z"},
                         {"message", {{"role", "assistant"}, {"content", content}}},
                         {"done", true},
                         {"done_reason", "stop"},
                         {"prompt_eval_count", promptTokens},
                         {"eval_count", completionTokens}})
      .dump();
}

std::string ollamaStream(const std::vector<std::string>& pieces) {
  std::string body;
  for (const auto& piece : pieces)
    body += nlohmann::json({{"model", "test-llava"}, {"message", {{"role", "assistant"}, {"content", piece}}}, {"done", false}}).dump() + "\n";
  return body + nlohmann::json({{"model", "test-llava"}, {"message", {{"role", "assistant"}, {"content", ""}}},
                                {"done", true}, {"done_reason", "stop"}, {"prompt_eval_count", 13}, {"eval_count", 5}})
                    .dump() +
         "\n";
}

ScriptedReply sseReply(const std::string& body, std::vector<std::size_t> splits) {
  ScriptedReply r;
  r.headers = {{"Content-Type", "text/event-stream"}, {"Cache-Control", "no-cache"}};
  r.body = body;
  r.splits = std::move(splits);
  return r;
}

}  // namespace gw::test
