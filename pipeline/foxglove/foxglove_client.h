// A client of the Foxglove WebSocket protocol (foxglove.websocket.v1, what foxglove_bridge serves):
// connects with the subprotocol, keeps the server's info and its advertised channels, subscribes
// to channels and hands each messageData on with its channel. Reconnects with backoff after a
// loss (transport/websocket_link.h, shared with the rosbridge client); a server that does not
// speak the subprotocol is refused once, without retrying.
#pragma once

#include "foxglove/foxglove_protocol.h"
#include "transport/websocket_link.h"

#include <QByteArray>
#include <QObject>
#include <QString>
#include <QTimer>
#include <QUrl>

#include <cstdint>
#include <map>
#include <memory>
#include <string>

class QWebSocket;

namespace gw::foxglove {

struct FoxgloveClientSettings {
  int initialBackoffMs = 500;  // first reconnect delay; doubles after each failed attempt
  int maxBackoffMs = 10000;
  bool reconnect = true;
  std::uint64_t maxMessageBytes = 256ull << 20;  // a larger message closes the connection
};

class FoxgloveClient : public QObject {
  Q_OBJECT

 public:
  enum class State { Disconnected, Connecting, Connected };
  Q_ENUM(State)

  explicit FoxgloveClient(FoxgloveClientSettings settings = {}, QObject* parent = nullptr);
  ~FoxgloveClient() override;

  void connectTo(const QUrl& url);
  void disconnectFromServer();

  State state() const { return state_; }
  bool isConnected() const { return state_ == State::Connected; }
  QString urlText() const { return link_.urlText(); }
  const ServerInfo& serverInfo() const { return serverInfo_; }
  const std::map<std::uint64_t, Channel>& channels() const { return channels_; }
  const Channel* channelOfTopic(const std::string& topic) const;
  // The channel a subscription of this connection reads; null once it is gone.
  const Channel* channelOfSubscription(std::uint32_t subscriptionId) const;

  // The new subscription's id, or 0 when not connected or the channel is not advertised.
  // Subscriptions end with the connection: after a reconnect, subscribe again.
  std::uint32_t subscribe(std::uint64_t channelId);
  void unsubscribe(std::uint32_t subscriptionId);

  std::uint64_t messagesIgnored() const { return ignored_; }

 signals:
  void stateChanged(gw::foxglove::FoxgloveClient::State state);
  void connected();
  void channelsChanged();  // an advertise or unadvertise arrived, or the connection ended
  // `payload` points into the received message: copy what is kept.
  void message(const gw::foxglove::Channel& channel, quint64 logTimeNs, const QByteArray& payload);
  void linkLost(const QString& why);
  // Something the operator must hear about: the server cannot be reached or does not speak the
  // protocol, or a message from it could not be used. Names the URL (and the channel).
  void error(const QString& message);
  void statusLine(const QString& line);

 private:
  friend struct FuzzAccess;  // fuzz/fuzz_foxglove.cpp feeds messages without a server
  void onConnected();
  void onText(const QString& text);
  void onBinary(const QByteArray& bytes);
  void handleText(const std::string& text);
  void handleBinary(const QByteArray& bytes);
  void dropConnectionState();
  bool send(const std::string& text);
  void setState(State s);
  void ignore(const QString& why);

  FoxgloveClientSettings settings_;
  transport::WebSocketLink link_;  // the socket, reconnected with backoff
  State state_ = State::Disconnected;
  bool unreachableReported_ = false;
  ServerInfo serverInfo_;
  std::map<std::uint64_t, Channel> channels_;
  std::map<std::uint32_t, std::uint64_t> subscriptions_;  // subscription id -> channel id
  std::uint32_t nextSubscription_ = 1;
  std::uint64_t ignored_ = 0;
};

}  // namespace gw::foxglove
