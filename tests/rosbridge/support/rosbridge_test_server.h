// A rosbridge v2 peer on 127.0.0.1 for the link tests: records every op it receives, forwards
// publishes to subscribers as rosbridge does (as JSON text, or CBOR for a CBOR subscription), answers test services, publishes sensor topics,
// and plays an arm that runs (or refuses, drops, stalls on) the plans the executor sends.
#pragma once

#include <QObject>
#include <QPointer>
#include <QTcpServer>
#include <QTimer>
#include <QUrl>
#include <QWebSocketServer>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

class QTcpSocket;
class QWebSocket;

namespace gw::test {

enum class ArmScript {
  Execute,        // acks the start, "running" and "done" per step, then "finished"
  DropAfterStep,  // as Execute, but drops every connection once step `param` (1-based) is done
  RefusePlan,     // acks the start, then publishes "refused"
  SlowAck,        // acks the start, but the first status comes `slowAckMs` later
  NoServices,     // every call_service fails as rosbridge answers for a service that is not there
  IgnoreCalls,    // never answers a call_service
};

class RosbridgeTestServer : public QObject {
  Q_OBJECT

 public:
  struct Received {
    int connection = 0;
    nlohmann::json frame;  // {"op": "not_json", "text": ...} for text that does not parse
  };

  explicit RosbridgeTestServer(QObject* parent = nullptr);
  ~RosbridgeTestServer() override;

  bool listen(quint16 port = 0);
  void stopListening();  // the open connections stay
  quint16 port() const { return port_; }
  QUrl url() const;

  // What clients sent, in order, over every connection so far.
  const std::vector<Received>& received() const { return received_; }
  // Ops of this kind; `name` (a topic or a service) narrows it when not empty.
  int count(const std::string& op, const std::string& name = "") const;
  std::vector<nlohmann::json> published(const std::string& topic) const;       // the msg objects
  std::vector<nlohmann::json> serviceCalls(const std::string& service) const;  // the frames
  void clearReceived() { received_.clear(); }
  int openConnections() const { return int(connections_.size()); }
  int connectionsAccepted() const { return nextConnectionId_ - 1; }
  bool isSubscribed(const std::string& topic) const;

  // To the connections subscribed to `topic`; returns how many got it.
  int publish(const std::string& topic, const nlohmann::json& msg);
  void sendRaw(const QString& text);  // to every connection, as it is
  void sendRawBinary(const QByteArray& bytes);  // a binary frame to every connection
  void dropConnections();             // aborts every connection (no close handshake)
  // Stops reading from every connection (so pings go unanswered) until resume().
  void pause();
  void resume();

  // The arm.
  void setArm(ArmScript script, int param = 0) { script_ = script, param_ = param; }
  void setStartOnPlan(bool on) { startOnPlan_ = on; }  // run a plan when it arrives, no service
  void publishStatus(const std::string& approvalId, const std::string& stepId,
                     const std::string& state, const std::string& message = "");
  int stopsReceived() const { return stopsReceived_; }
  int stepMs = 5;
  int slowAckMs = 1500;
  std::string planTopic = "/groundwork/plan", statusTopic = "/groundwork/status",
              stopTopic = "/groundwork/stop", startService = "/groundwork/start",
              stopService = "/groundwork/stop_execution";

 signals:
  void frameReceived(const nlohmann::json& frame);
  void clientConnected();
  void clientDisconnected();

 private:
  struct Connection {
    int id = 0;
    QWebSocket* ws = nullptr;
    QPointer<QTcpSocket> tcp;
    std::set<std::string> subscriptions;
    // Topics subscribed with "compression": "cbor", and their types: their publishes go as CBOR
    // in binary frames, uint8[] data as bytes, as rosbridge's cbor_conversion sends them.
    std::map<std::string, std::string> cborTopics;
  };

  void onTcpConnection();
  void onWebSocketConnection();
  void onText(Connection& c, const QString& text);
  void onPublish(const nlohmann::json& frame);
  void onCallService(Connection& c, const nlohmann::json& frame);
  void answer(Connection& c, const nlohmann::json& frame, bool result,
              const nlohmann::json& values);
  void startPlan(const std::string& approvalId);
  void schedule(int delayMs, std::function<void()> action);
  void cancelArm();
  void removeConnection(QWebSocket* ws);
  void sendTo(Connection& c, const nlohmann::json& frame);

  QTcpServer tcp_;
  QWebSocketServer ws_;
  quint16 port_ = 0;
  std::vector<std::unique_ptr<Connection>> connections_;
  std::vector<QPointer<QTcpSocket>> handshaking_;
  int nextConnectionId_ = 1;
  std::vector<Received> received_;
  bool paused_ = false;

  ArmScript script_ = ArmScript::Execute;
  int param_ = 0;
  bool startOnPlan_ = false;
  std::map<std::string, nlohmann::json> plans_;  // approval id -> the plan message's JSON
  std::deque<std::pair<int, std::function<void()>>> armQueue_;  // (delay, action)
  QTimer armTimer_;
  int stopsReceived_ = 0;
};

}  // namespace gw::test
