// A client of the rosbridge v2 protocol (JSON over WebSocket; a topic's messages as CBOR when it
// is subscribed so): topics, service calls, heartbeats and reconnection with backoff. The executor and the live frame source talk to a robot through it.
#pragma once

#include "core/result.h"
#include "transport/websocket_link.h"

#include <QElapsedTimer>
#include <QMetaType>
#include <QObject>
#include <QString>
#include <QTimer>
#include <QUrl>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

class QWebSocket;

namespace gw::rosbridge {

struct RosbridgeClientSettings {
  int initialBackoffMs = 500;  // first reconnect delay; doubles after each failed attempt
  int maxBackoffMs = 10000;
  bool reconnect = true;
  int heartbeatMs = 1000;         // a WebSocket ping this often while connected
  int heartbeatTimeoutMs = 3000;  // no pong for this long: the link is lost
  // A stream's client: any message received also proves the link alive. A client that reads a
  // fast sensor stream more slowly than it arrives sees the server's pongs late, queued behind
  // the data, and would drop a working link. Off for the robot link: there a pong is what proves
  // that the server still reads what it is sent (a stop, a plan).
  bool trafficKeepsAlive = false;
  int serviceTimeoutMs = 5000;    // default for callService
  // Messages above this are dropped and reported; above twice this the socket itself refuses
  // them and the connection closes (their bytes would have to be held to skip them).
  std::uint64_t maxMessageBytes = 64ull << 20;
};

// The outcome of one call_service: `ok` when a service_response came with result true.
struct ServiceReply {
  bool ok = false;
  bool answered = false;  // a service_response arrived (false: timeout or lost connection)
  nlohmann::json values;  // the response's values (rosbridge puts an error text here on failure)
  std::string error;      // why not ok, one line naming the service and the server
};

class RosbridgeClient : public QObject {
  Q_OBJECT

 public:
  enum class State { Disconnected, Connecting, Connected };
  Q_ENUM(State)
  // How rosbridge sends a subscribed topic's messages: JSON text (uint8[] fields as base64), or
  // CBOR in binary frames ("compression": "cbor", rosbridge 0.11 and later; uint8[] fields as
  // raw bytes), which spares an image stream the base64 and the JSON text.
  enum class Compression { None, Cbor };
  using ServiceCallback = std::function<void(const ServiceReply&)>;

  explicit RosbridgeClient(RosbridgeClientSettings settings = {}, QObject* parent = nullptr);
  ~RosbridgeClient() override;

  // Connects (ws://host:port) and keeps reconnecting after losses until disconnectFromServer().
  void connectTo(const QUrl& url);
  void disconnectFromServer();

  State state() const { return state_; }
  bool isConnected() const { return state_ == State::Connected; }
  QUrl url() const { return link_.url(); }
  QString urlText() const { return link_.urlText(); }
  const RosbridgeClientSettings& settings() const { return settings_; }

  // Topics stay advertised / subscribed across reconnects: they are sent again on each connect.
  void advertise(const std::string& topic, const std::string& type);
  void unadvertise(const std::string& topic);
  void subscribe(const std::string& topic, const std::string& type, int throttleRateMs = 0,
                 int queueLength = 0, Compression compression = Compression::None);
  void unsubscribe(const std::string& topic);
  // False (and a statusLine) when not connected: nothing is queued for later.
  bool publish(const std::string& topic, const nlohmann::json& msg);
  // Calls `done` exactly once, later (never inside this call): on the matching service_response,
  // on timeout (timeoutMs < 0: the settings' default), or when the connection drops first.
  // Returns the call's id.
  std::string callService(const std::string& service, const nlohmann::json& args,
                          ServiceCallback done, int timeoutMs = -1);

  // For tests and the GUI's log.
  int framesIgnored() const { return framesIgnored_; }
  int connectAttempts() const { return link_.attempts(); }  // since the last success
  int nextBackoffMs() const { return link_.nextBackoffMs(); }

 signals:
  void stateChanged(gw::rosbridge::RosbridgeClient::State state);
  void connected();
  void linkLost(const QString& why);
  void reconnectScheduled(int delayMs, int attempt);
  void topicMessage(const QString& topic, const nlohmann::json& msg);
  void statusLine(const QString& line);

 private:
  // The fuzz harness (fuzz/fuzz_ros_status.cpp) feeds frames and sets up a run without a server.
  friend struct FuzzAccess;
  struct Subscription {
    std::string type;
    int throttleRateMs = 0, queueLength = 0;
    Compression compression = Compression::None;
  };
  struct PendingCall {
    std::string service;
    ServiceCallback done;
    std::unique_ptr<QTimer> timer;
  };

  void onConnected();
  void onText(const QString& text);
  void onBinary(const QByteArray& bytes);
  void handleFrame(const std::string& text);  // a text frame: JSON
  void handleCbor(const QByteArray& bytes);    // a binary frame: CBOR
  void handleParsed(const Result<nlohmann::json>& parsed, const char* notParsed, std::size_t bytes);
  void handleMessage(const nlohmann::json& frame);
  static nlohmann::json subscribeFrame(const std::string& topic, const Subscription& sub);
  void handleServiceResponse(const nlohmann::json& frame);
  void onHeartbeat();
  void loseLink(const QString& why);
  void reportLoss(const QString& why);
  void failPendingCalls(const std::string& why);
  void finishCall(const std::string& id, ServiceReply reply);
  bool send(const nlohmann::json& frame);
  void setState(State s);
  void report(const QString& line);
  void ignoreFrame(const QString& why);

  RosbridgeClientSettings settings_;
  transport::WebSocketLink link_;  // the socket, reconnected with backoff
  State state_ = State::Disconnected;
  bool lossReported_ = false;
  QTimer heartbeatTimer_;
  QElapsedTimer sinceLastPong_;
  int framesIgnored_ = 0;
  std::uint64_t nextCallId_ = 1;
  std::map<std::string, std::string> advertised_;  // topic -> type
  std::map<std::string, Subscription> subscribed_;
  std::map<std::string, PendingCall> pending_;
};

}  // namespace gw::rosbridge

Q_DECLARE_METATYPE(nlohmann::json)
