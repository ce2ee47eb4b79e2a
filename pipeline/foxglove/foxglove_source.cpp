#include "foxglove/foxglove_source.h"
#include "core/qstring.h"
#include "core/encoding.h"

#include "core/json_limits.h"
#include "recordings/message_codecs.h"
#include "recordings/recording.h"

#include <utility>

namespace gw::foxglove {
namespace {

using recordings::MessageKind;

const char* roleName(int role) {
  static const char* names[] = {"colour", "depth", "camera info", "cloud"};
  return names[role];
}

}  // namespace

FoxgloveLiveSource::FoxgloveLiveSource(FoxgloveClient& client, transport::LiveTopics topics,
                                       QObject* parent)
    : LiveFrameSource(topics, parent), client_(client) {
  const std::pair<Role, const std::string*> asked[] = {{Role::Colour, &topics.colourTopic},
                                                       {Role::Depth, &topics.depthTopic},
                                                       {Role::Info, &topics.cameraInfoTopic},
                                                       {Role::Cloud, &topics.cloudTopic}};
  for (const auto& [role, topic] : asked)
    if (!topic->empty()) wanted_.push_back(Wanted{role, *topic});
  connect(&client_, &FoxgloveClient::channelsChanged, this, [this] { onChannels(); });
  connect(&client_, &FoxgloveClient::message, this,
          [this](const Channel& c, quint64 t, const QByteArray& payload) { onMessage(c, t, payload); });
  connect(&client_, &FoxgloveClient::linkLost, this, [this](const QString& why) { emit linkLost(why); });
  connect(&client_, &FoxgloveClient::error, this, [this](const QString& why) { fail(why.toStdString()); });
  connect(&client_, &FoxgloveClient::statusLine, this, [this](const QString& line) { emit statusLine(line); });
  onChannels();
}

FoxgloveLiveSource::~FoxgloveLiveSource() {
  for (const Wanted& w : wanted_)
    if (w.subscription) client_.unsubscribe(w.subscription);
}

std::string FoxgloveLiveSource::describe() const {
  return "live Foxglove channels " + topicsText() + " on " + client_.urlText().toStdString();
}

std::vector<std::string> FoxgloveLiveSource::subscribedTopics() const {
  std::vector<std::string> out;
  for (const Wanted& w : wanted_)
    if (w.subscription && client_.channelOfSubscription(w.subscription)) out.push_back(w.topic);
  return out;
}

std::string FoxgloveLiveSource::channelName(const Channel& channel) const {
  return client_.urlText().toStdString() + ": channel " + channel.topic + " (id " +
         std::to_string(channel.id) + ")";
}

Status FoxgloveLiveSource::usable(const Channel& channel, Role role) const {
  const std::string& enc = channel.encoding;
  if (enc != "cdr" && enc != "ros1" && enc != "json")
    return makeError(channelName(channel) + ": unknown message encoding '" + truncateUtf8(enc, 40) +
                     "' (accepted: cdr, ros1, json)");
  const MessageKind kind = recordings::kindOfType(channel.schemaName);
  bool fits = false;
  const char* expected = "";
  switch (role) {
    case Role::Colour:
    case Role::Depth:
      fits = kind == MessageKind::Image || kind == MessageKind::CompressedImage;
      expected = "sensor_msgs/Image or sensor_msgs/CompressedImage";
      break;
    case Role::Info:
      fits = kind == MessageKind::CameraInfo;
      expected = "sensor_msgs/CameraInfo";
      break;
    case Role::Cloud:
      fits = kind == MessageKind::PointCloud2;
      expected = "sensor_msgs/PointCloud2";
      break;
  }
  if (!fits)
    return makeError(channelName(channel) + ": its schema '" + truncateUtf8(channel.schemaName, 80) +
                     "' is not one a " + roleName(int(role)) + " topic carries (" + expected + ")");
  return {};
}

void FoxgloveLiveSource::onChannels() {
  std::string advertised;
  for (const auto& [id, c] : client_.channels())
    if (advertised.size() < 300) advertised += (advertised.empty() ? "" : ", ") + c.topic;
  for (Wanted& w : wanted_) {
    if (w.subscription && !client_.channelOfSubscription(w.subscription)) w.subscription = 0;
    if (w.refusedChannel && !client_.channels().count(w.refusedChannel)) w.refusedChannel = 0;
    if (w.subscription || !client_.isConnected()) continue;
    const Channel* channel = client_.channelOfTopic(w.topic);
    if (!channel) {
      if (!w.reportedMissing && !client_.channels().empty())
        emit statusLine(qs(client_.urlText().toStdString() + ": waiting for " + roleName(int(w.role)) +
                          " topic " + w.topic + " to be advertised (advertised now: " + advertised + ")"));
      w.reportedMissing = !client_.channels().empty();
      continue;
    }
    if (auto st = usable(*channel, w.role); !st) {
      if (w.refusedChannel != channel->id) fail(st.error());
      w.refusedChannel = channel->id;
      continue;
    }
    w.subscription = client_.subscribe(channel->id);
    w.reportedMissing = false;
    if (w.subscription)
      emit statusLine(qs("subscribed to " + channelName(*channel) + ", " + channel->schemaName + " in " +
                        channel->encoding));
  }
}

void FoxgloveLiveSource::onMessage(const Channel& channel, std::uint64_t logTimeNs,
                                   const QByteArray& payload) {
  (void)logTimeNs;  // frames carry their header stamps, as the rosbridge stream's do
  const std::string bytes(payload.constData(), std::size_t(payload.size()));
  for (const Wanted& w : wanted_) {
    const Channel* mine = w.subscription ? client_.channelOfSubscription(w.subscription) : nullptr;
    if (mine && mine->id == channel.id) decode(w, channel, bytes);
  }
}

void FoxgloveLiveSource::decode(const Wanted& w, const Channel& channel, const std::string& bytes) {
  const std::string what = client_.urlText().toStdString() + " channel " + channel.topic;
  const MessageKind kind = recordings::kindOfType(channel.schemaName);
  nlohmann::json msg;
  if (channel.encoding == "json") {
    auto parsed = parseJsonBounded(bytes, what + ": the JSON message");
    if (!parsed) return fail(parsed.error());
    msg = std::move(*parsed);
  }
  const bool json = channel.encoding == "json";
  if (w.role == Role::Colour || w.role == Role::Depth) {
    Result<transport::RosImage> image = makeError("");
    if (!json) {
      image = recordings::decodeImageMessage(channel.encoding, kind == MessageKind::CompressedImage,
                                             bytes, what);
    } else if (kind == MessageKind::CompressedImage) {
      auto data = transport::decodeByteField(msg, "data", what);
      if (!data) return fail(data.error());
      const auto format = msg.find("format");
      image = transport::compressedImageFromFields(
          format != msg.end() && format->is_string() ? format->get<std::string>() : std::string(),
          *data, transport::decodeHeader(msg), what);
    } else {
      image = transport::decodeImage(msg, what);
    }
    if (!image) return fail(image.error());
    return takeImage(w.role == Role::Colour, std::move(*image));
  }
  if (w.role == Role::Info) {
    auto info = json ? transport::decodeCameraInfo(msg, what)
                     : recordings::decodeCameraInfoMessage(channel.encoding, bytes, what);
    if (!info) return fail(info.error());
    return takeCameraInfo(*info);
  }
  auto cloud = json ? transport::decodePointCloud2(msg, what)
                    : recordings::decodeCloudMessage(channel.encoding, bytes, what);
  if (!cloud) return fail(cloud.error());
  const double stampS = json ? transport::decodeHeader(msg).stampS : double(cloud->header.stamp) / 1e6;
  takeCloud(*cloud, stampS);
}

}  // namespace gw::foxglove
