#include "rosbridge/rosbridge_client.h"
#include "core/qstring.h"
#include "core/encoding.h"

#include "core/json_limits.h"

#include <QWebSocket>
#include <algorithm>
#include <utility>

namespace gw::rosbridge {
namespace {

transport::WebSocketLinkSettings linkSettings(const RosbridgeClientSettings& s) {
  transport::WebSocketLinkSettings link;
  link.initialBackoffMs = s.initialBackoffMs, link.maxBackoffMs = s.maxBackoffMs;
  link.reconnect = s.reconnect;
  // Up to twice the accepted size the socket takes a message (and this client reports it as too
  // large); above that the socket refuses it and the connection closes.
  link.maxIncomingBytes = 2 * s.maxMessageBytes;
  return link;
}

}  // namespace

RosbridgeClient::RosbridgeClient(RosbridgeClientSettings settings, QObject* parent)
    : QObject(parent), settings_(settings), link_(linkSettings(settings)) {
  qRegisterMetaType<nlohmann::json>();
  qRegisterMetaType<gw::rosbridge::RosbridgeClient::State>();
  settings_.heartbeatMs = std::max(10, settings_.heartbeatMs);
  settings_.heartbeatTimeoutMs = std::max(settings_.heartbeatMs, settings_.heartbeatTimeoutMs);
  connect(&heartbeatTimer_, &QTimer::timeout, this, [this] { onHeartbeat(); });
  connect(&link_, &transport::WebSocketLink::connecting, this, [this] {
    lossReported_ = false;
    setState(State::Connecting);
  });
  connect(&link_, &transport::WebSocketLink::opened, this, [this] { onConnected(); });
  connect(&link_, &transport::WebSocketLink::closed, this, [this](const QString& why, bool wasOpen) {
    if (wasOpen) return loseLink(why);
    report(why);
    setState(State::Disconnected);
  });
  connect(&link_, &transport::WebSocketLink::retryScheduled, this, [this](int delay, int attempt) {
    report("reconnecting to " + urlText() + " in " + QString::number(delay) + " ms (attempt " +
           QString::number(attempt) + ")");
    emit reconnectScheduled(delay, attempt);
  });
  connect(&link_, &transport::WebSocketLink::textReceived, this, [this](const QString& t) { onText(t); });
  connect(&link_, &transport::WebSocketLink::binaryReceived, this, [this](const QByteArray& b) { onBinary(b); });
  connect(&link_, &transport::WebSocketLink::pong, this, [this] { sinceLastPong_.restart(); });
}

RosbridgeClient::~RosbridgeClient() = default;

void RosbridgeClient::connectTo(const QUrl& url) {
  if (link_.socket()) failPendingCalls("the client reconnects to " + url.toString().toStdString());
  heartbeatTimer_.stop();
  link_.open(url);
}

void RosbridgeClient::disconnectFromServer() {
  heartbeatTimer_.stop();
  link_.close();
  failPendingCalls("the client disconnected from " + urlText().toStdString());
  setState(State::Disconnected);
}

void RosbridgeClient::onConnected() {
  sinceLastPong_.start();
  heartbeatTimer_.start(settings_.heartbeatMs);
  setState(State::Connected);
  report("connected to " + urlText());
  for (const auto& [topic, type] : advertised_)
    send({{"op", "advertise"}, {"topic", topic}, {"type", type}});
  for (const auto& [topic, sub] : subscribed_) send(subscribeFrame(topic, sub));
  emit connected();
}

void RosbridgeClient::onHeartbeat() {
  if (state_ != State::Connected || !link_.socket()) return;
  if (sinceLastPong_.elapsed() > settings_.heartbeatTimeoutMs) {
    const QString why = "no answer to heartbeats from " + urlText() + " for " +
                        QString::number(sinceLastPong_.elapsed()) + " ms";
    heartbeatTimer_.stop();
    setState(State::Disconnected);
    failPendingCalls(why.toStdString());
    reportLoss(why);
    link_.drop();  // reconnects when wanted
    return;
  }
  link_.socket()->ping();
}

// A connection that was up is gone: every caller waiting on it hears why, once.
void RosbridgeClient::loseLink(const QString& why) {
  heartbeatTimer_.stop();
  setState(State::Disconnected);
  failPendingCalls(why.toStdString());
  reportLoss(why);
}

void RosbridgeClient::reportLoss(const QString& why) {
  if (lossReported_) return;
  lossReported_ = true;
  report("link lost: " + why);
  emit linkLost(why);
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
  handleParsed(parseCborBounded(reinterpret_cast<const std::uint8_t*>(bytes.constData()),
                                std::size_t(bytes.size()), "a binary message"),
               "a binary message that is not CBOR", std::size_t(bytes.size()));
}

void RosbridgeClient::handleFrame(const std::string& text) {
  handleParsed(parseJsonBounded(text, "a message"), "a message that is not JSON", text.size());
}

void RosbridgeClient::handleParsed(const Result<nlohmann::json>& parsed, const char* notParsed,
                                   std::size_t bytes) {
  if (!parsed) {
    const bool deep = parsed.error().find("nested more than") != std::string::npos;
    ignoreFrame(QString(notParsed) + " (" + QString::number(bytes) + " bytes" +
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
    emit topicMessage(qs(frame["topic"].get<std::string>()), frame["msg"]);
  } else if (op == "service_response") {
    handleServiceResponse(frame);
  } else if (op == "status") {
    const auto text = frame.contains("msg") && frame["msg"].is_string()
                          ? frame["msg"].get<std::string>()
                          : std::string("(no text)");
    const auto level = frame.contains("level") && frame["level"].is_string()
                           ? frame["level"].get<std::string>()
                           : std::string("info");
    report("rosbridge " + qs(level) + " from " + urlText() + ": " + qs(text));
  } else {
    ignoreFrame("an op this client does not handle: \"" + qs(truncateUtf8(op, 64)) + "\"");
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
    ignoreFrame("a service_response for no pending call (id " + qs(truncateUtf8(id, 80)) + ")");
    return;
  }
  ServiceReply reply;
  reply.answered = true;
  reply.values = frame.contains("values") ? frame["values"] : nlohmann::json();
  reply.ok =
      frame.contains("result") && frame["result"].is_boolean() && frame["result"].get<bool>();
  if (!reply.ok) {
    std::string detail = reply.values.is_string() ? reply.values.get<std::string>()
                                                  : truncateUtf8(dumpLenient(reply.values), 200);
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
    report("not published on " + qs(topic) + ": not connected to " + urlText());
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
  if (!link_.socket() || state_ != State::Connected) return false;
  const std::string text = dumpLenient(frame);
  return link_.socket()->sendTextMessage(QString::fromUtf8(text.data(), qsizetype(text.size()))) >= 0;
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
