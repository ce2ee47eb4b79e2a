#include "foxglove/foxglove_client.h"
#include "core/qstring.h"
#include "core/encoding.h"

#include <QWebSocket>

#include <algorithm>
#include <utility>

namespace gw::foxglove {
namespace {

transport::WebSocketLinkSettings linkSettings(const FoxgloveClientSettings& s) {
  transport::WebSocketLinkSettings link;
  link.initialBackoffMs = s.initialBackoffMs, link.maxBackoffMs = s.maxBackoffMs;
  link.reconnect = s.reconnect;
  link.maxIncomingBytes = s.maxMessageBytes;
  link.subprotocols = {QString::fromLatin1(kSubprotocol)};
  return link;
}

}  // namespace

FoxgloveClient::FoxgloveClient(FoxgloveClientSettings settings, QObject* parent)
    : QObject(parent), settings_(settings), link_(linkSettings(settings)) {
  qRegisterMetaType<gw::foxglove::FoxgloveClient::State>();
  using transport::WebSocketLink;
  connect(&link_, &WebSocketLink::connecting, this, [this] { setState(State::Connecting); });
  connect(&link_, &WebSocketLink::opened, this, [this] { onConnected(); });
  connect(&link_, &WebSocketLink::closed, this, [this](const QString& why, bool wasOpen) {
    setState(State::Disconnected);
    dropConnectionState();
    emit statusLine(why);
    if (wasOpen) {
      emit linkLost(why);
    } else if (!unreachableReported_) {
      unreachableReported_ = true;  // once until a connection succeeds; the retries go on
      emit error(why);
    }
  });
  connect(&link_, &WebSocketLink::retryScheduled, this, [this](int delay, int attempt) {
    emit statusLine("reconnecting to " + urlText() + " in " + QString::number(delay) + " ms (attempt " +
                    QString::number(attempt) + ")");
  });
  connect(&link_, &WebSocketLink::textReceived, this, [this](const QString& t) { onText(t); });
  connect(&link_, &WebSocketLink::binaryReceived, this, [this](const QByteArray& b) { onBinary(b); });
}

FoxgloveClient::~FoxgloveClient() = default;

void FoxgloveClient::connectTo(const QUrl& url) {
  unreachableReported_ = false;
  link_.open(url);
}

void FoxgloveClient::disconnectFromServer() {
  link_.close();
  dropConnectionState();
  setState(State::Disconnected);
}

void FoxgloveClient::onConnected() {
  QWebSocket* socket = link_.socket();
  if (socket->subprotocol() != QLatin1String(kSubprotocol)) {
    const QString answered = socket->subprotocol().isEmpty()
                                 ? QStringLiteral("it answered without a subprotocol")
                                 : "it answered '" + socket->subprotocol().left(80) + "'";
    const QString why = urlText() + " does not speak the Foxglove WebSocket protocol: asked for the "
                        "subprotocol " + QLatin1String(kSubprotocol) + ", " + answered +
                        " (a rosbridge server is opened as a rosbridge stream instead)";
    link_.close();  // retrying would get the same answer
    setState(State::Disconnected);
    emit statusLine(why);
    emit error(why);
    return;
  }
  unreachableReported_ = false;
  setState(State::Connected);
  emit statusLine("connected to " + urlText() + " (" + QLatin1String(kSubprotocol) + ")");
  emit connected();
}

void FoxgloveClient::dropConnectionState() {
  const bool had = !channels_.empty() || !subscriptions_.empty();
  channels_.clear();
  subscriptions_.clear();
  serverInfo_ = {};
  if (had) emit channelsChanged();
}

void FoxgloveClient::onText(const QString& text) {
  if (std::uint64_t(text.size()) > settings_.maxMessageBytes) {
    ignore("a text message of " + QString::number(text.size()) + " characters");
    return;
  }
  handleText(text.toStdString());
}

void FoxgloveClient::handleText(const std::string& text) {
  auto parsed = parseServerText(text);
  if (!parsed) return ignore(qs(parsed.error()));
  ServerMessage& m = *parsed;
  using K = ServerMessage::Kind;
  if (m.kind == K::ServerInfo) {
    serverInfo_ = std::move(m.info);
    emit statusLine("server " + qs(serverInfo_.name) + " at " + urlText());
  } else if (m.kind == K::Status) {
    static const char* levels[] = {"info", "warning", "error"};
    const int level = std::clamp(m.statusLevel, 0, 2);
    emit statusLine(urlText() + " says (" + levels[level] + "): " + qs(truncateUtf8(m.statusText, 400)));
  } else if (m.kind == K::Advertise) {
    for (const std::string& problem : m.problems) ignore(qs(problem));
    for (Channel& c : m.channels) channels_[c.id] = std::move(c);
    emit channelsChanged();
  } else if (m.kind == K::Unadvertise) {
    for (std::uint64_t id : m.channelIds) {
      channels_.erase(id);
      for (auto it = subscriptions_.begin(); it != subscriptions_.end();)
        it = it->second == id ? subscriptions_.erase(it) : std::next(it);
    }
    emit channelsChanged();
  }
  // Other operations (advertiseServices, parameterValues, ...) are not used by a frame source.
}

void FoxgloveClient::onBinary(const QByteArray& bytes) { handleBinary(bytes); }

void FoxgloveClient::handleBinary(const QByteArray& bytes) {
  const std::string_view view(bytes.constData(), std::size_t(bytes.size()));
  const std::uint8_t opcode = binaryOpcode(view);
  if (opcode == std::uint8_t(BinaryOpcode::Time)) return;  // the server's clock; frames carry stamps
  auto data = parseMessageData(view);
  if (!data) {
    QString why = urlText() + ": " + qs(data.error());
    if (opcode == std::uint8_t(BinaryOpcode::MessageData) && view.size() >= 5) {
      std::uint32_t sub = 0;
      for (int i = 3; i >= 0; --i) sub = sub << 8 | std::uint8_t(view[1 + std::size_t(i)]);
      if (const Channel* c = channelOfSubscription(sub))
        why += " (subscription " + QString::number(sub) + ", channel " + qs(c->topic) + ")";
    }
    ++ignored_;
    emit error(why);
    return;
  }
  const auto sub = subscriptions_.find(data->subscriptionId);
  if (sub == subscriptions_.end()) return;  // a message sent before an unsubscribe arrived
  const auto channel = channels_.find(sub->second);
  if (channel == channels_.end()) return;
  const QByteArray payload = QByteArray::fromRawData(data->payload.data(), qsizetype(data->payload.size()));
  emit message(channel->second, data->logTimeNs, payload);
}

const Channel* FoxgloveClient::channelOfTopic(const std::string& topic) const {
  for (const auto& [id, c] : channels_)
    if (c.topic == topic) return &c;
  return nullptr;
}

const Channel* FoxgloveClient::channelOfSubscription(std::uint32_t subscriptionId) const {
  const auto sub = subscriptions_.find(subscriptionId);
  if (sub == subscriptions_.end()) return nullptr;
  const auto channel = channels_.find(sub->second);
  return channel == channels_.end() ? nullptr : &channel->second;
}

std::uint32_t FoxgloveClient::subscribe(std::uint64_t channelId) {
  if (!isConnected() || !channels_.count(channelId)) return 0;
  const std::uint32_t id = nextSubscription_++;
  if (nextSubscription_ == 0) nextSubscription_ = 1;
  subscriptions_[id] = channelId;
  send(subscribeText({{id, channelId}}));
  return id;
}

void FoxgloveClient::unsubscribe(std::uint32_t subscriptionId) {
  if (subscriptions_.erase(subscriptionId) && isConnected()) send(unsubscribeText({subscriptionId}));
}

bool FoxgloveClient::send(const std::string& text) {
  if (!link_.socket() || state_ != State::Connected) return false;
  return link_.socket()->sendTextMessage(QString::fromStdString(text)) >= 0;
}

void FoxgloveClient::setState(State s) {
  if (s == state_) return;
  state_ = s;
  emit stateChanged(s);
}

void FoxgloveClient::ignore(const QString& why) {
  ++ignored_;
  emit statusLine("ignored from " + urlText() + ": " + why);
}

}  // namespace gw::foxglove
