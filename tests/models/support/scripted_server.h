// ScriptedServer: a real HTTP/1.1 server on 127.0.0.1 (random port, POSIX sockets, one thread)
// that answers each connection with the next scripted reply, including broken ones (hang,
// connection reset, truncated body, bodies sent in pieces), and keeps every request it received.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace gw::test {

struct ScriptedReply {
  enum class Kind { Respond, Hang, Reset, Truncate };
  Kind kind = Kind::Respond;
  int status = 200;
  std::vector<std::pair<std::string, std::string>> headers;
  std::string body;
  // Respond: when not empty the body goes out in pieces cut at these offsets, with `pauseMs`
  // between them and no Content-Length (the end of the body is the end of the connection).
  std::vector<std::size_t> splits;
  int pauseMs = 3;
  std::size_t truncateAt = 0;  // Truncate: bytes of the body sent before closing
  bool resetAtCut = false;     // Truncate: close with a reset (RST) instead of an orderly close
  int hangMs = 30000;          // Hang: how long to hold the connection without a byte
};

struct ReceivedRequest {
  std::string method, path;
  std::map<std::string, std::string> headers;  // names in lower case
  std::string body;
  double atMs = 0;  // since the server started
};

class ScriptedServer {
 public:
  ScriptedServer();  // listens at once; port() is valid after construction
  ~ScriptedServer();
  ScriptedServer(const ScriptedServer&) = delete;
  ScriptedServer& operator=(const ScriptedServer&) = delete;

  int port() const { return port_; }
  std::string baseUrl() const { return "http://127.0.0.1:" + std::to_string(port_); }
  bool listening() const { return listenFd_ >= 0; }

  void push(ScriptedReply reply);
  void setFallback(ScriptedReply reply);  // answered when the script is used up (default: 500)
  std::vector<ReceivedRequest> requests() const;
  std::size_t requestCount() const;
  std::size_t pending() const;

 private:
  void serve();
  void handle(int fd);
  void reply(int fd, const ScriptedReply& r);
  ScriptedReply next();

  int listenFd_ = -1;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  std::deque<ScriptedReply> script_;
  ScriptedReply fallback_;
  std::vector<ReceivedRequest> requests_;
  std::thread thread_;
  double startedMs_ = 0;
};

ScriptedReply jsonReply(int status, const std::string& body,
                        std::vector<std::pair<std::string, std::string>> headers = {});
// Bodies in each protocol's shape.
std::string openAiCompletion(const std::string& content, int promptTokens = 11, int completionTokens = 7,
                             const std::string& finishReason = "stop");
std::string openAiStream(const std::vector<std::string>& pieces, int promptTokens = 11, int completionTokens = 7);
std::string ollamaChat(const std::string& content, int promptTokens = 13, int completionTokens = 5);
std::string ollamaStream(const std::vector<std::string>& pieces);
ScriptedReply sseReply(const std::string& body, std::vector<std::size_t> splits = {});

}  // namespace gw::test
