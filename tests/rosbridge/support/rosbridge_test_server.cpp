#include "support/rosbridge_test_server.h"

#include <QTcpSocket>
#include <QWebSocket>
#include <algorithm>
#include <utility>

namespace gw::test {
namespace {

std::string text(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
}

// The JSON a std_msgs/String carries, or null.
nlohmann::json stringPayload(const nlohmann::json& msg) {
  const std::string data = text(msg, "data");
  const auto j = nlohmann::json::parse(data, nullptr, false);
  return j.is_discarded() ? nlohmann::json() : j;
}

}  // namespace

RosbridgeTestServer::RosbridgeTestServer(QObject* parent)
    : QObject(parent), ws_("rosbridge test server", QWebSocketServer::NonSecureMode) {
  connect(&tcp_, &QTcpServer::newConnection, this, [this] { onTcpConnection(); });
  connect(&ws_, &QWebSocketServer::newConnection, this, [this] { onWebSocketConnection(); });
  armTimer_.setSingleShot(true);
  connect(&armTimer_, &QTimer::timeout, this, [this] {
    if (armQueue_.empty()) return;
    auto action = std::move(armQueue_.front().second);
    armQueue_.pop_front();
    if (!armQueue_.empty()) armTimer_.start(armQueue_.front().first);
    action();
  });
}

RosbridgeTestServer::~RosbridgeTestServer() {
  cancelArm();
  for (auto& c : connections_) {
    QObject::disconnect(c->ws, nullptr, this, nullptr);
    c->ws->abort();
    delete c->ws;
  }
}

bool RosbridgeTestServer::listen(quint16 port) {
  if (!tcp_.listen(QHostAddress::LocalHost, port)) return false;
  port_ = tcp_.serverPort();
  return true;
}

void RosbridgeTestServer::stopListening() { tcp_.close(); }

QUrl RosbridgeTestServer::url() const { return QUrl("ws://127.0.0.1:" + QString::number(port_)); }

// Owning the TCP side lets pause() stop reading for real: the WebSocket then never sees a ping.
void RosbridgeTestServer::onTcpConnection() {
  while (QTcpSocket* s = tcp_.nextPendingConnection()) {
    // Nagle's wait for the client's delayed ACK would hold each status back ~40 ms on loopback.
    s->setSocketOption(QAbstractSocket::LowDelayOption, 1);
    handshaking_.emplace_back(s);
    ws_.handleConnection(s);
  }
}

void RosbridgeTestServer::onWebSocketConnection() {
  while (QWebSocket* ws = ws_.nextPendingConnection()) {
    auto c = std::make_unique<Connection>();
    c->id = nextConnectionId_++;
    c->ws = ws;
    for (auto it = handshaking_.begin(); it != handshaking_.end();) {
      if (!*it) {
        it = handshaking_.erase(it);
      } else if ((*it)->peerPort() == ws->peerPort()) {
        c->tcp = *it;
        it = handshaking_.erase(it);
      } else {
        ++it;
      }
    }
    Connection* raw = c.get();
    connect(ws, &QWebSocket::textMessageReceived, this,
            [this, raw](const QString& t) { onText(*raw, t); });
    connect(ws, &QWebSocket::disconnected, this, [this, ws] { removeConnection(ws); });
    if (paused_ && c->tcp) c->tcp->blockSignals(true);
    connections_.push_back(std::move(c));
    emit clientConnected();
  }
}

void RosbridgeTestServer::removeConnection(QWebSocket* ws) {
  const auto it = std::find_if(connections_.begin(), connections_.end(),
                               [ws](const auto& c) { return c->ws == ws; });
  if (it == connections_.end()) return;
  QObject::disconnect(ws, nullptr, this, nullptr);
  ws->deleteLater();
  connections_.erase(it);
  emit clientDisconnected();
}

void RosbridgeTestServer::onText(Connection& c, const QString& t) {
  nlohmann::json frame = nlohmann::json::parse(t.toStdString(), nullptr, false);
  if (frame.is_discarded() || !frame.is_object())
    frame = {{"op", "not_json"}, {"text", t.left(200).toStdString()}};
  received_.push_back({c.id, frame});
  emit frameReceived(frame);
  const std::string op = text(frame, "op");
  if (op == "subscribe") {
    c.subscriptions.insert(text(frame, "topic"));
    if (text(frame, "compression") == "cbor")
      c.cborTopics[text(frame, "topic")] = text(frame, "type");
    else
      c.cborTopics.erase(text(frame, "topic"));
  } else if (op == "unsubscribe") {
    c.subscriptions.erase(text(frame, "topic"));
    c.cborTopics.erase(text(frame, "topic"));
  } else if (op == "publish") {
    onPublish(frame);
  } else if (op == "call_service") {
    onCallService(c, frame);
  }
}

void RosbridgeTestServer::onPublish(const nlohmann::json& frame) {
  const std::string topic = text(frame, "topic");
  const nlohmann::json msg = frame.contains("msg") ? frame["msg"] : nlohmann::json::object();
  if (topic == planTopic) {
    const nlohmann::json plan = stringPayload(msg);
    const std::string id = plan.is_object() ? text(plan, "approval_id") : "";
    if (!id.empty()) {
      plans_[id] = plan;
      if (startOnPlan_) startPlan(id);
    }
  } else if (topic == stopTopic) {
    ++stopsReceived_;
    cancelArm();
  }
  publish(topic, msg);  // rosbridge hands a publish to every subscriber, the sender included
}

void RosbridgeTestServer::onCallService(Connection& c, const nlohmann::json& frame) {
  const std::string service = text(frame, "service");
  const nlohmann::json args = frame.contains("args") ? frame["args"] : nlohmann::json::object();
  if (script_ == ArmScript::IgnoreCalls || service == "/test/silent") return;
  if (script_ == ArmScript::NoServices) {
    answer(c, frame, false, "Service " + service + " does not exist");
    return;
  }
  if (service == "/test/echo") return answer(c, frame, true, args);
  if (service == "/test/fail") return answer(c, frame, false, "the test service failed");
  if (service == stopService) {
    ++stopsReceived_;
    cancelArm();
    return answer(c, frame, true, {{"success", true}});
  }
  if (service == startService) {
    const std::string id = text(args, "approval_id");
    if (!plans_.count(id))
      return answer(c, frame, false, "no plan was received for approval " + id);
    answer(c, frame, true, {{"success", true}});
    startPlan(id);
    return;
  }
  answer(c, frame, false, "Service " + service + " does not exist");
}

void RosbridgeTestServer::answer(Connection& c, const nlohmann::json& frame, bool result,
                                 const nlohmann::json& values) {
  nlohmann::json reply = {{"op", "service_response"},
                          {"service", text(frame, "service")},
                          {"values", values},
                          {"result", result}};
  if (frame.contains("id")) reply["id"] = frame["id"];
  sendTo(c, reply);
}

void RosbridgeTestServer::startPlan(const std::string& approvalId) {
  cancelArm();
  const nlohmann::json plan = plans_[approvalId];
  if (script_ == ArmScript::RefusePlan) {
    schedule(stepMs, [this, approvalId] {
      publishStatus(approvalId, "", "refused", "the target of step 2 is outside the workspace");
    });
    return;
  }
  const auto steps = plan.contains("task_steps") && plan["task_steps"].is_array()
                         ? plan["task_steps"]
                         : nlohmann::json::array();
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const std::string stepId = text(steps[i], "step_id");
    const int firstDelay = script_ == ArmScript::SlowAck ? slowAckMs : stepMs;
    schedule(i == 0 ? firstDelay : stepMs,
             [this, approvalId, stepId] { publishStatus(approvalId, stepId, "running"); });
    schedule(stepMs, [this, approvalId, stepId] { publishStatus(approvalId, stepId, "done"); });
    if (script_ == ArmScript::DropAfterStep && int(i) + 1 == param_) {
      schedule(0, [this] { dropConnections(); });
      return;
    }
  }
  schedule(stepMs, [this, approvalId] { publishStatus(approvalId, "", "finished"); });
}

void RosbridgeTestServer::publishStatus(const std::string& approvalId, const std::string& stepId,
                                        const std::string& state, const std::string& message) {
  const nlohmann::json status = {
      {"approval_id", approvalId}, {"step_id", stepId}, {"state", state}, {"message", message}};
  publish(statusTopic, {{"data", status.dump()}});
}

void RosbridgeTestServer::schedule(int delayMs, std::function<void()> action) {
  armQueue_.emplace_back(delayMs, std::move(action));
  if (!armTimer_.isActive()) armTimer_.start(armQueue_.front().first);
}

void RosbridgeTestServer::cancelArm() {
  armQueue_.clear();
  armTimer_.stop();
}

int RosbridgeTestServer::count(const std::string& op, const std::string& name) const {
  return int(std::count_if(received_.begin(), received_.end(), [&](const Received& r) {
    if (text(r.frame, "op") != op) return false;
    return name.empty() || text(r.frame, "topic") == name || text(r.frame, "service") == name;
  }));
}

std::vector<nlohmann::json> RosbridgeTestServer::published(const std::string& topic) const {
  std::vector<nlohmann::json> out;
  for (const auto& r : received_)
    if (text(r.frame, "op") == "publish" && text(r.frame, "topic") == topic)
      out.push_back(r.frame.contains("msg") ? r.frame["msg"] : nlohmann::json());
  return out;
}

std::vector<nlohmann::json> RosbridgeTestServer::serviceCalls(const std::string& service) const {
  std::vector<nlohmann::json> out;
  for (const auto& r : received_)
    if (text(r.frame, "op") == "call_service" && text(r.frame, "service") == service)
      out.push_back(r.frame);
  return out;
}

bool RosbridgeTestServer::isSubscribed(const std::string& topic) const {
  for (const auto& c : connections_)
    if (c->subscriptions.count(topic)) return true;
  return false;
}

int RosbridgeTestServer::publish(const std::string& topic, const nlohmann::json& msg) {
  const nlohmann::json frame = {{"op", "publish"}, {"topic", topic}, {"msg", msg}};
  int n = 0;
  for (auto& c : connections_)
    if (c->subscriptions.count(topic)) sendTo(*c, frame), ++n;
  return n;
}

void RosbridgeTestServer::sendRaw(const QString& t) {
  for (auto& c : connections_) c->ws->sendTextMessage(t);
}

void RosbridgeTestServer::sendRawBinary(const QByteArray& bytes) {
  for (auto& c : connections_) c->ws->sendBinaryMessage(bytes);
}

void RosbridgeTestServer::sendTo(Connection& c, const nlohmann::json& frame) {
  const auto cbor = c.cborTopics.find(text(frame, "topic"));
  if (text(frame, "op") != "publish" || cbor == c.cborTopics.end()) {
    c.ws->sendTextMessage(QString::fromStdString(frame.dump()));
    return;
  }
  // The messages here carry their uint8[] data as base64 text, as rosbridge's JSON does; the
  // CBOR form carries the bytes.
  nlohmann::json out = frame;
  const std::string& type = cbor->second;
  const bool hasBytes = type.find("Image") != std::string::npos || type.find("PointCloud2") != std::string::npos;
  nlohmann::json& msg = out["msg"];
  if (hasBytes && msg.is_object() && msg.contains("data") && msg["data"].is_string()) {
    const auto text = QByteArray::fromStdString(msg["data"].get<std::string>());
    const auto bytes = QByteArray::fromBase64Encoding(text, QByteArray::AbortOnBase64DecodingErrors);
    if (bytes) msg["data"] = nlohmann::json::binary(std::vector<std::uint8_t>(bytes.decoded.begin(), bytes.decoded.end()));
  }
  const std::vector<std::uint8_t> encoded = nlohmann::json::to_cbor(out);
  c.ws->sendBinaryMessage(QByteArray(reinterpret_cast<const char*>(encoded.data()), qsizetype(encoded.size())));
}

void RosbridgeTestServer::dropConnections() {
  std::vector<QWebSocket*> sockets;
  for (auto& c : connections_) sockets.push_back(c->ws);
  for (QWebSocket* ws : sockets) {
    ws->abort();
    removeConnection(ws);
  }
}

void RosbridgeTestServer::pause() {
  paused_ = true;
  for (auto& c : connections_)
    if (c->tcp) c->tcp->blockSignals(true);
}

void RosbridgeTestServer::resume() {
  paused_ = false;
  std::vector<QWebSocket*> gone;
  for (auto& c : connections_) {
    if (!c->tcp) continue;
    c->tcp->blockSignals(false);
    // Signals missed while paused: a peer that left, or bytes that are waiting.
    if (c->tcp->state() != QAbstractSocket::ConnectedState)
      gone.push_back(c->ws);
    else if (c->tcp->bytesAvailable() > 0)
      emit c->tcp->readyRead();
  }
  for (QWebSocket* ws : gone) removeConnection(ws);
}

}  // namespace gw::test
