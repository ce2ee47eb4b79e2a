#include "transport/websocket_link.h"

#include <QWebSocket>
#include <QWebSocketHandshakeOptions>

#include <algorithm>
#include <utility>

namespace gw::transport {

WebSocketLink::WebSocketLink(WebSocketLinkSettings settings, QObject* parent)
    : QObject(parent), settings_(std::move(settings)) {
  settings_.initialBackoffMs = std::max(1, settings_.initialBackoffMs);
  settings_.maxBackoffMs = std::max(settings_.initialBackoffMs, settings_.maxBackoffMs);
  backoffMs_ = settings_.initialBackoffMs;
  retryTimer_.setSingleShot(true);
  connect(&retryTimer_, &QTimer::timeout, this, [this] {
    if (wanted_) start();
  });
}

WebSocketLink::~WebSocketLink() {
  if (socket_) {
    QObject::disconnect(socket_.get(), nullptr, this, nullptr);
    socket_->abort();
  }
}

void WebSocketLink::open(const QUrl& url) {
  wanted_ = true;
  url_ = url;
  backoffMs_ = settings_.initialBackoffMs;
  attempts_ = 0;
  retryTimer_.stop();
  start();
}

void WebSocketLink::close() {
  wanted_ = false;
  retryTimer_.stop();
  discardSocket(false);
}

void WebSocketLink::drop() {
  discardSocket(true);
  if (wanted_ && settings_.reconnect) scheduleRetry();
}

void WebSocketLink::discardSocket(bool abort) {
  open_ = false;
  if (!socket_) return;
  QObject::disconnect(socket_.get(), nullptr, this, nullptr);
  if (abort)
    socket_->abort();
  else
    socket_->close();
  socket_.release()->deleteLater();
}

void WebSocketLink::start() {
  discardSocket(true);
  socket_ = std::make_unique<QWebSocket>();
  QWebSocket* s = socket_.get();
  const auto limit = qint64(std::min<std::uint64_t>(settings_.maxIncomingBytes, std::uint64_t(1) << 62));
  s->setMaxAllowedIncomingMessageSize(limit);
  s->setMaxAllowedIncomingFrameSize(limit);
  connect(s, &QWebSocket::connected, this, [this] {
    open_ = true;
    backoffMs_ = settings_.initialBackoffMs;
    attempts_ = 0;
    emit opened();
  });
  connect(s, &QWebSocket::disconnected, this, [this] { onSocketClosed(); });
  connect(s, QOverload<QAbstractSocket::SocketError>::of(&QWebSocket::error), this,
          [this](QAbstractSocket::SocketError) {
            // A refused connection reports here and may never say "disconnected".
            if (socket_ && socket_->state() == QAbstractSocket::UnconnectedState) onSocketClosed();
          });
  connect(s, &QWebSocket::textMessageReceived, this, &WebSocketLink::textReceived);
  connect(s, &QWebSocket::binaryMessageReceived, this, &WebSocketLink::binaryReceived);
  connect(s, &QWebSocket::pong, this, [this](quint64, const QByteArray&) { emit pong(); });
  ++attempts_;
  emit connecting();
  QWebSocketHandshakeOptions options;
  options.setSubprotocols(settings_.subprotocols);
  s->open(url_, options);
}

void WebSocketLink::onSocketClosed() {
  if (!socket_) return;
  const bool wasOpen = open_;
  QString why;
  if (wasOpen) {
    why = "the server " + urlText() + " closed the connection";
    if (socket_->closeCode() != QWebSocketProtocol::CloseCodeNormal || !socket_->closeReason().isEmpty())
      why += " (code " + QString::number(int(socket_->closeCode())) +
             (socket_->closeReason().isEmpty() ? "" : ": " + socket_->closeReason()) + ")";
  } else {
    why = "cannot connect to " + urlText() + ": " + socket_->errorString();
  }
  open_ = false;
  QObject::disconnect(socket_.get(), nullptr, this, nullptr);
  socket_.release()->deleteLater();
  emit closed(why, wasOpen);
  if (wanted_ && settings_.reconnect) scheduleRetry();
}

void WebSocketLink::scheduleRetry() {
  if (!wanted_ || retryTimer_.isActive()) return;
  const int delay = backoffMs_;
  emit retryScheduled(delay, attempts_ + 1);
  retryTimer_.start(delay);
  backoffMs_ = std::min(settings_.maxBackoffMs, 2 * backoffMs_);
}

}  // namespace gw::transport
