#include "rosbridge/ros_frame_source.h"

#include <utility>

namespace gw::rosbridge {

RosLiveSource::RosLiveSource(RosbridgeClient& client, RosLiveSourceSettings settings,
                             QObject* parent)
    : LiveFrameSource(settings, parent), client_(client), settings_(std::move(settings)) {
  connect(&client_, &RosbridgeClient::topicMessage, this,
          [this](const QString& topic, const nlohmann::json& msg) {
            onMessage(topic.toStdString(), msg);
          });
  connect(&client_, &RosbridgeClient::linkLost, this, [this](const QString& why) { emit linkLost(why); });
  // queue_length 1: rosbridge itself keeps only the newest message for a slow link.
  const int throttle = settings_.throttleRateMs;
  const auto bulk = settings_.cbor ? RosbridgeClient::Compression::Cbor : RosbridgeClient::Compression::None;
  if (!settings_.colourTopic.empty())
    client_.subscribe(settings_.colourTopic, "sensor_msgs/Image", throttle, 1, bulk);
  if (!settings_.depthTopic.empty())
    client_.subscribe(settings_.depthTopic, "sensor_msgs/Image", throttle, 1, bulk);
  if (!settings_.cameraInfoTopic.empty())
    client_.subscribe(settings_.cameraInfoTopic, "sensor_msgs/CameraInfo", throttle, 1);
  if (!settings_.cloudTopic.empty())
    client_.subscribe(settings_.cloudTopic, "sensor_msgs/PointCloud2", throttle, 1, bulk);
}

RosLiveSource::~RosLiveSource() {
  for (const std::string* t : {&settings_.colourTopic, &settings_.depthTopic,
                               &settings_.cameraInfoTopic, &settings_.cloudTopic})
    if (!t->empty()) client_.unsubscribe(*t);
}

std::string RosLiveSource::describe() const {
  return "live rosbridge topics " + topicsText() + " on " + client_.urlText().toStdString();
}

void RosLiveSource::onMessage(const std::string& topic, const nlohmann::json& msg) {
  const auto& s = settings_;
  const bool colour = !s.colourTopic.empty() && topic == s.colourTopic;
  const bool depth = !s.depthTopic.empty() && topic == s.depthTopic;
  if (colour || depth) {
    auto image = transport::decodeImage(msg, topic);
    if (!image) return fail(image.error());
    if (colour) takeImage(true, *image);
    if (depth) takeImage(false, std::move(*image));
  }
  if (!s.cameraInfoTopic.empty() && topic == s.cameraInfoTopic) {
    auto info = transport::decodeCameraInfo(msg, topic);
    if (!info) return fail(info.error());
    takeCameraInfo(*info);
  }
  if (!s.cloudTopic.empty() && topic == s.cloudTopic) {
    auto cloud = transport::decodePointCloud2(msg, topic);
    if (!cloud) return fail(cloud.error());
    takeCloud(*cloud, transport::decodeHeader(msg).stampS);
  }
}

}  // namespace gw::rosbridge
