#include "document/live_input.h"

#include "foxglove/foxglove_client.h"
#include "foxglove/foxglove_source.h"
#include "rosbridge/rosbridge_client.h"

#include <QUrl>

namespace gw::document {

LiveInput::LiveInput(std::function<bool()> holds, QObject* parent) : QObject(parent), holds_(std::move(holds)) {}

LiveInput::~LiveInput() { close(); }

Status LiveInput::open(const QString& url, const rosbridge::RosLiveSourceSettings& topics, LiveProtocol protocol) {
  const QUrl u(url);
  if (!u.isValid() || (u.scheme() != QStringLiteral("ws") && u.scheme() != QStringLiteral("wss")))
    return makeError(tr("live stream: expected ws://HOST:PORT, got '%1'").arg(url).toStdString());
  close();
  url_ = url;
  if (protocol == LiveProtocol::Foxglove) {
    foxglove_ = std::make_unique<foxglove::FoxgloveClient>();
    source_ = std::make_unique<foxglove::FoxgloveLiveSource>(*foxglove_, topics);
    // Until a frame arrives, what the server said (a topic not advertised yet) is the status.
    connect(source_.get(), &transport::LiveFrameSource::statusLine, this, [this](const QString& line) {
      if (taken_ == 0) emit status(Health::Warn, line);
    });
    // No server there, or not a Foxglove one: an error until a connection succeeds.
    connect(foxglove_.get(), &foxglove::FoxgloveClient::error, this, [this](const QString& why) {
      if (foxglove_ && !foxglove_->isConnected()) emit status(Health::Error, why);
    });
  } else {
    rosbridge::RosbridgeClientSettings link;
    link.trafficKeepsAlive = true;  // a stream read slower than it comes still proves the link up
    rosbridge_ = std::make_unique<rosbridge::RosbridgeClient>(link);
    source_ = std::make_unique<rosbridge::RosLiveSource>(*rosbridge_, topics);
  }
  taken_ = 0;
  connect(source_.get(), &transport::LiveFrameSource::frameReady, this, [this] { onFrameReady(); });
  connect(source_.get(), &transport::LiveFrameSource::frameHeld, this, [this](const Frame& f) { emit frameHeld(f); });
  connect(source_.get(), &transport::LiveFrameSource::error, this,
          [this](const QString& why) { emit status(Health::Warn, why); });
  connect(source_.get(), &transport::LiveFrameSource::linkLost, this, [this](const QString& why) {
    emit status(Health::Warn, tr("live stream %1 lost: %2 (reconnecting)").arg(url_, why));
  });
  emit status(Health::Warn, tr("live stream %1: waiting for the first frame").arg(url_));
  if (foxglove_)
    foxglove_->connectTo(u);
  else
    rosbridge_->connectTo(u);
  return {};
}

void LiveInput::close() {
  source_.reset();
  if (rosbridge_) rosbridge_->disconnectFromServer();
  rosbridge_.reset();
  if (foxglove_) foxglove_->disconnectFromServer();
  foxglove_.reset();
}

void LiveInput::resume() {
  if (source_ && !holds_()) source_->setBusy(false);
}

void LiveInput::onFrameReady() {
  if (!source_) return;
  if (holds_()) {
    source_->setBusy(true);  // the newest frame waits; older ones are dropped and counted
    if (auto frame = source_->frame(0)) emit frameHeld(*frame);
    return;
  }
  auto frame = source_->frame(0);
  if (!frame) return;
  source_->setBusy(true);  // until the document has perceived it and calls resume()
  ++taken_;
  const QString description = tr("live %1, frame %2 (%3 dropped)")
                                  .arg(url_)
                                  .arg(taken_)
                                  .arg(qulonglong(source_->framesDropped()));
  emit frameTaken(*frame, description);
}

}  // namespace gw::document
