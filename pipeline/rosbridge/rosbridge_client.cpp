#include "rosbridge/rosbridge_client.h"

#include "core/json_limits.h"

#include <QWebSocket>
#include <algorithm>
#include <utility>

namespace gw::rosbridge {
namespace {

// Dumps never throw on strings that are not UTF-8 (they come from plans and file names).
std::string dumpJson(const nlohmann::json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

QString q(const std::string& s) { return QString::fromStdString(s); }

}  // namespace

RosbridgeClient::RosbridgeClient(RosbridgeClientSettings settings, QObject* parent)
    : QObject(parent), settings_(settings) {
  qRegisterMetaType<nlohmann::json>();
  qRegisterMetaType<gw::rosbridge::RosbridgeClient::State>();
  settings_.initialBackoffMs = std::max(1, settings_.initialBackoffMs);
  settings_.maxBackoffMs = std::max(settings_.initialBackoffMs, settings_.maxBackoffMs);
  settings_.heartbeatMs = std::max(10, settings_.heartbeatMs);
  settings_.heartbeatTimeoutMs = std::max(settings_.heartbeatMs, settings_.heartbeatTimeoutMs);
  backoffMs_ = settings_.initialBackoffMs;
  reconnectTimer_.setSingleShot(true);
  connect(&reconnectTimer_, &QTimer::timeout, this, [this] {
    if (wanted_) open();
  });
  connect(&heartbeatTimer_, &QTimer::timeout, this, [this] { onHeartbeat(); });
}

RosbridgeClient::~RosbridgeClient() {
  if (socket_) {
    QObject::disconnect(socket_.get(), nullptr, this, nullptr);
    socket_->abort();
  }
}

void RosbridgeClient::connectTo(const QUrl& url) {
  wanted_ = true;
  url_ = url;
  backoffMs_ = settings_.initialBackoffMs;
  connectAttempts_ = 0;
  reconnectTimer_.stop();
  open();
}

void RosbridgeClient::disconnectFromServer() {
  wanted_ = false;
  reconnectTimer_.stop();
  heartbeatTimer_.stop();
  if (socket_) {
    QObject::disconnect(socket_.get(), nullptr, this, nullptr);
    socket_->close();
    socket_.release()->deleteLater();
  }
  failPendingCalls("the client disconnected from " + urlText().toStdString());
  setState(State::Disconnected);
}

void RosbridgeClient::open() {
  heartbeatTimer_.stop();
  if (socket_) {
    QObject::disconnect(socket_.get(), nullptr, this, nullptr);
    socket_->abort();
    socket_.release()->deleteLater();
    failPendingCalls("the client reconnects to " + url_.toString().toStdString());
  }
  socket_ = std::make_unique<QWebSocket>();
  QWebSocket* s = socket_.get();
  s->setMaxAllowedIncomingMessageSize(2 * settings_.maxMessageBytes);
  s->setMaxAllowedIncomingFrameSize(2 * settings_.maxMessageBytes);
  connect(s, &QWebSocket::connected, this, [this] { onConnected(); });
  connect(s, &QWebSocket::disconnected, this, [this] { onSocketClosed(); });
  connect(s, QOverload<QAbstractSocket::SocketError>::of(&QWebSocket::error), this,
          [this](QAbstractSocket::SocketError) {
            // A refused connection reports here and may never say "disconnected".
            if (socket_ && socket_->state() == QAbstractSocket::UnconnectedState) onSocketClosed();
          });
  connect(s, &QWebSocket::textMessageReceived, this, [this](const QString& t) { onText(t); });
  connect(s, &QWebSocket::binaryMessageReceived, this,
          [this](const QByteArray& b) { onBinary(b); });
  connect(s, &QWebSocket::pong, this,
          [this](quint64, const QByteArray&) { sinceLastPong_.restart(); });
  ++connectAttempts_;
  lossReported_ = false;
  setState(State::Connecting);
  s->open(url_);
}

void RosbridgeClient::onConnected() {
  backoffMs_ = settings_.initialBackoffMs;
  connectAttempts_ = 0;
  sinceLastPong_.start();
  heartbeatTimer_.start(settings_.heartbeatMs);
  setState(State::Connected);
  report("connected to " + urlText());
  for (const auto& [topic, type] : advertised_)
    send({{"op", "advertise"}, {"topic", topic}, {"type", type}});
  for (const auto& [topic, sub] : subscribed_) send(subscribeFrame(topic, sub));
  emit connected();
}

void RosbridgeClient::onSocketClosed() {
  if (!socket_) return;
  const bool wasConnected = state_ == State::Connected;
  QString why;
  if (wasConnected) {
    why = "the server " + urlText() + " closed the connection";
    if (socket_->closeCode() != QWebSocketProtocol::CloseCodeNormal ||
        !socket_->closeReason().isEmpty())
      why += " (code " + QString::number(int(socket_->closeCode())) +
             (socket_->closeReason().isEmpty() ? "" : ": " + socket_->closeReason()) + ")";
  } else {
    why = "cannot connect to " + urlText() + ": " + socket_->errorString();
  }
  QObject::disconnect(socket_.get(), nullptr, this, nullptr);
  socket_.release()->deleteLater();
  if (wasConnected) {
    loseLink(why);
    return;
  }
  report(why);
  setState(State::Disconnected);
  if (wanted_ && settings_.reconnect) scheduleReconnect();
}

void RosbridgeClient::onHeartbeat() {
  if (state_ != State::Connected || !socket_) return;
  if (sinceLastPong_.elapsed() > settings_.heartbeatTimeoutMs) {
    const QString why = "no answer to heartbeats from " + urlText() + " for " +
                        QString::number(sinceLastPong_.elapsed()) + " ms";
    QObject::disconnect(socket_.get(), nullptr, this, nullptr);
    socket_->abort();
    socket_.release()->deleteLater();
    loseLink(why);
    return;
  }
  socket_->ping();
}

// A connection that was up is gone: every caller waiting on it hears why, once.
void RosbridgeClient::loseLink(const QString& why) {
  heartbeatTimer_.stop();
  setState(State::Disconnected);
  failPendingCalls(why.toStdString());
  if (!lossReported_) {
    lossReported_ = true;
    report("link lost: " + why);
    emit linkLost(why);
  }
  if (wanted_ && settings_.reconnect) scheduleReconnect();
}

void RosbridgeClient::scheduleReconnect() {
  if (!wanted_ || reconnectTimer_.isActive()) return;
  const int delay = backoffMs_;
  report("reconnecting to " + urlText() + " in " + QString::number(delay) + " ms (attempt " +
         QString::number(connectAttempts_ + 1) + ")");
  emit reconnectScheduled(delay, connectAttempts_ + 1);
  reconnectTimer_.start(delay);
  backoffMs_ = std::min(settings_.maxBackoffMs, 2 * backoffMs_);
}

void RosbridgeClient::onText(const QString& text) {
  if (settings_.trafficKeepsAlive) sinceLastPong_.restart();
  // Each UTF-16 unit is at least one UTF-8 byte, so this bounds the size before converting.
  if (std::uint64_t(text.size()) > settings_.maxMessageBytes) {
    ignoreFrame("a message of " + QString::number(text.size()) + " characters, more than the " +
                QString::number(settings_.maxMessageBytes) + " bytes accepted");
    return;
  }
  const QByteArray utf8 = text.toUtf8();
  if (std::uint64_t(utf8.size()) > settings_.maxMessageBytes) {
    ignoreFrame("a message of " + QString::number(utf8.size()) + " bytes, more than the " +
                QString::number(settings_.maxMessageBytes) + " accepted");
    return;
  }
  handleFrame(utf8.toStdString());
}

void RosbridgeClient::onBinary(const QByteArray& bytes) {
  if (settings_.trafficKeepsAlive) sinceLastPong_.restart();
  // rosbridge sends binary frames for the topics subscribed with CBOR compression.
  if (std::uint64_t(bytes.size()) > settings_.maxMessageBytes) {
    ignoreFrame("a binary message of " + QString::number(bytes.size()) + " bytes, more than the " +
                QString::number(settings_.maxMessageBytes) + " accepted");
    return;
  }
  handleCbor(bytes);
}

void RosbridgeClient::handleCbor(const QByteArray& bytes) {
  auto parsed = parseCborBounded(reinterpret_cast<const std::uint8_t*>(bytes.constData()),
                                 std::size_t(bytes.size()), "a binary message");
  if (!parsed) {
    const bool deep = parsed.error().find("nested more than") != std::string::npos;
    ignoreFrame("a binary message that is not CBOR (" + QString::number(bytes.size()) + " bytes" +
                (deep ? QString(", nested more than %1 levels deep").arg(kMaxJsonDepth) : QString()) + ")");
    return;
  }
  handleMessage(*parsed);
}

void RosbridgeClient::handleFrame(const std::string& text) {
  auto parsed = parseJsonBounded(text, "a message");
  if (!parsed) {
    const bool deep = parsed.error().find("nested more than") != std::string::npos;
    ignoreFrame("a message that is not JSON (" + QString::number(text.size()) + " bytes" +
                (deep ? QString(", nested more than %1 levels deep").arg(kMaxJsonDepth) : QString()) + ")");
    return;
  }
  handleMessage(*parsed);
}

void RosbridgeClient::handleMessage(const nlohmann::json& frame) {
  if (!frame.is_object() || !frame.contains("op") || !frame["op"].is_string()) {
    ignoreFrame("a JSON message without an \"op\"");
    return;
  }
  const std::string op = frame["op"].get<std::string>();
  if (op == "publish") {
    if (!frame.contains("topic") || !frame["topic"].is_string() || !frame.contains("msg") ||
        !frame["msg"].is_object()) {
      ignoreFrame("a publish without a topic name or a msg object");
      return;
    }
    emit topicMessage(q(frame["topic"].get<std::string>()), frame["msg"]);
  } else if (op == "service_response") {
    handleServiceResponse(frame);
  } else if (op == "status") {
    const auto text = frame.contains("msg") && frame["msg"].is_string()
                          ? frame["msg"].get<std::string>()
                          : std::string("(no text)");
    const auto level = frame.contains("level") && frame["level"].is_string()
                           ? frame["level"].get<std::string>()
                           : std::string("info");
    report("rosbridge " + q(level) + " from " + urlText() + ": " + q(text));
  } else {
    ignoreFrame("an op this client does not handle: \"" + q(op.substr(0, 64)) + "\"");
  }
}

void RosbridgeClient::handleServiceResponse(const nlohmann::json& frame) {
  if (!frame.contains("id") || !frame["id"].is_string()) {
    ignoreFrame("a service_response without an id");
    return;
  }
  const std::string id = frame["id"].get<std::string>();
  const auto it = pending_.find(id);
  if (it == pending_.end()) {
    ignoreFrame("a service_response for no pending call (id " + q(id.substr(0, 80)) + ")");
    return;
  }
  ServiceReply reply;
  reply.answered = true;
  reply.values = frame.contains("values") ? frame["values"] : nlohmann::json();
  reply.ok =
      frame.contains("result") && frame["result"].is_boolean() && frame["result"].get<bool>();
  if (!reply.ok) {
    std::string detail = reply.values.is_string() ? reply.values.get<std::string>()
                                                  : dumpJson(reply.values).substr(0, 200);
    reply.error = "service " + it->second.service + " on " + urlText().toStdString() +
                  " answered with a failure" + (detail.empty() ? "" : ": " + detail);
  }
  finishCall(id, std::move(reply));
}

void RosbridgeClient::advertise(const std::string& topic, const std::string& type) {
  advertised_[topic] = type;
  if (isConnected()) send({{"op", "advertise"}, {"topic", topic}, {"type", type}});
}

void RosbridgeClient::unadvertise(const std::string& topic) {
  if (advertised_.erase(topic) && isConnected()) send({{"op", "unadvertise"}, {"topic", topic}});
}

void RosbridgeClient::subscribe(const std::string& topic, const std::string& type,
                                int throttleRateMs, int queueLength, Compression compression) {
  const Subscription sub{type, std::max(0, throttleRateMs), std::max(0, queueLength), compression};
  subscribed_[topic] = sub;
  if (isConnected()) send(subscribeFrame(topic, sub));
}

nlohmann::json RosbridgeClient::subscribeFrame(const std::string& topic, const Subscription& sub) {
  nlohmann::json frame = {{"op", "subscribe"}, {"topic", topic}, {"type", sub.type}};
  if (sub.throttleRateMs > 0) frame["throttle_rate"] = sub.throttleRateMs;
  if (sub.queueLength > 0) frame["queue_length"] = sub.queueLength;
  if (sub.compression == Compression::Cbor) frame["compression"] = "cbor";
  return frame;
}

void RosbridgeClient::unsubscribe(const std::string& topic) {
  if (subscribed_.erase(topic) && isConnected()) send({{"op", "unsubscribe"}, {"topic", topic}});
}

bool RosbridgeClient::publish(const std::string& topic, const nlohmann::json& msg) {
  if (!isConnected()) {
    report("not published on " + q(topic) + ": not connected to " + urlText());
    return false;
  }
  return send({{"op", "publish"}, {"topic", topic}, {"msg", msg}});
}

std::string RosbridgeClient::callService(const std::string& service, const nlohmann::json& args,
                                         ServiceCallback done, int timeoutMs) {
  const std::string id = "call_service:" + service + ":" + std::to_string(nextCallId_++);
  if (!isConnected()) {
    ServiceReply reply;
    reply.error = "service " + service + " not called: not connected to " + urlText().toStdString();
    QTimer::singleShot(0, this, [done = std::move(done), reply] {
      if (done) done(reply);
    });
    return id;
  }
  PendingCall call;
  call.service = service;
  call.done = std::move(done);
  call.timer = std::make_unique<QTimer>();
  call.timer->setSingleShot(true);
  const int ms = timeoutMs < 0 ? settings_.serviceTimeoutMs : timeoutMs;
  connect(call.timer.get(), &QTimer::timeout, this, [this, id, service, ms] {
    ServiceReply reply;
    reply.error = "no answer from service " + service + " on " + urlText().toStdString() +
                  " within " + std::to_string(ms) + " ms";
    finishCall(id, std::move(reply));
  });
  call.timer->start(ms);
  pending_.emplace(id, std::move(call));
  nlohmann::json frame = {{"op", "call_service"}, {"id", id}, {"service", service}};
  if (!args.is_null()) frame["args"] = args;
  send(frame);
  return id;
}

void RosbridgeClient::finishCall(const std::string& id, ServiceReply reply) {
  const auto it = pending_.find(id);
  if (it == pending_.end()) return;
  ServiceCallback done = std::move(it->second.done);
  it->second.timer->stop();
  it->second.timer.release()->deleteLater();  // this may run inside the timer's own signal
  pending_.erase(it);
  if (done) done(reply);
}

void RosbridgeClient::failPendingCalls(const std::string& why) {
  std::vector<std::string> ids;
  for (const auto& entry : pending_) ids.push_back(entry.first);
  for (const auto& id : ids) {
    const auto it = pending_.find(id);
    if (it == pending_.end()) continue;
    ServiceReply reply;
    reply.error = "service " + it->second.service + " got no answer: " + why;
    finishCall(id, std::move(reply));
  }
}

bool RosbridgeClient::send(const nlohmann::json& frame) {
  if (!socket_ || state_ != State::Connected) return false;
  const std::string text = dumpJson(frame);
  return socket_->sendTextMessage(QString::fromUtf8(text.data(), qsizetype(text.size()))) >= 0;
}

void RosbridgeClient::setState(State s) {
  if (s == state_) return;
  state_ = s;
  emit stateChanged(s);
}

void RosbridgeClient::report(const QString& line) { emit statusLine(line); }

void RosbridgeClient::ignoreFrame(const QString& why) {
  ++framesIgnored_;
  report("ignored from " + urlText() + ": " + why);
}

}  // namespace gw::rosbridge
