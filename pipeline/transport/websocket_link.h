// A WebSocket connection that keeps itself up: it opens a URL, says why a connection closed or
// could not be made, and opens it again after a delay that doubles with each failed attempt (up
// to a maximum), until it is closed on purpose. The rosbridge client and the Foxglove client
// (foxglove/) both speak their protocol over one; what a lost link means to a caller (pending
// service calls, subscriptions, heartbeats) stays with each client.
#pragma once

#include <QObject>
#include <QString>
#include <QStringList>
#include <QTimer>
#include <QUrl>

#include <cstdint>
#include <memory>

class QWebSocket;

namespace gw::transport {

struct WebSocketLinkSettings {
  int initialBackoffMs = 500;  // first reconnect delay; doubles after each failed attempt
  int maxBackoffMs = 10000;
  bool reconnect = true;
  std::uint64_t maxIncomingBytes = 128ull << 20;  // a larger message or frame closes the connection
  QStringList subprotocols;                        // asked for in the opening handshake
};

class WebSocketLink : public QObject {
  Q_OBJECT

 public:
  explicit WebSocketLink(WebSocketLinkSettings settings, QObject* parent = nullptr);
  ~WebSocketLink() override;

  // Wanted from now on: opens `url` at once (a connection already there is aborted) and the
  // backoff starts over.
  void open(const QUrl& url);
  // Not wanted any more: the socket closes politely and nothing reconnects.
  void close();
  // The open connection is unusable (its heartbeats went unanswered, say): the socket is aborted
  // without a `closed` signal (the caller reports why) and, when wanted, a reconnect is scheduled.
  void drop();

  QWebSocket* socket() const { return socket_.get(); }  // null between connections
  bool isOpen() const { return open_; }
  bool wanted() const { return wanted_; }
  QUrl url() const { return url_; }
  QString urlText() const { return url_.toString(); }
  int attempts() const { return attempts_; }  // connect attempts since the last success
  int nextBackoffMs() const { return backoffMs_; }

 signals:
  void connecting();  // an attempt started
  void opened();      // the handshake is done
  // The server closed the connection (`wasOpen`) or the attempt failed; `why` names the URL and
  // the cause. When wanted, `retryScheduled` follows.
  void closed(const QString& why, bool wasOpen);
  void retryScheduled(int delayMs, int attempt);
  void textReceived(const QString& text);
  void binaryReceived(const QByteArray& bytes);
  void pong();

 private:
  void start();
  void onSocketClosed();
  void scheduleRetry();
  void discardSocket(bool abort);

  WebSocketLinkSettings settings_;
  std::unique_ptr<QWebSocket> socket_;
  QUrl url_;
  bool wanted_ = false, open_ = false;
  QTimer retryTimer_;
  int backoffMs_ = 0, attempts_ = 0;
};

}  // namespace gw::transport
