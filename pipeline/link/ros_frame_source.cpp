#include "link/ros_frame_source.h"

#include <cmath>
#include <limits>
#include <utility>

namespace gw::link {

RosLiveSource::RosLiveSource(RosbridgeClient& client, RosLiveSourceSettings settings,
                             QObject* parent)
    : QObject(parent), client_(client), settings_(std::move(settings)) {
  settings_.pairingWindow = std::max(1, settings_.pairingWindow);
  connect(&client_, &RosbridgeClient::topicMessage, this,
          [this](const QString& topic, const nlohmann::json& msg) {
            onMessage(topic.toStdString(), msg);
          });
  // queue_length 1: rosbridge itself keeps only the newest message for a slow link.
  const int throttle = settings_.throttleRateMs;
  if (!settings_.colourTopic.empty())
    client_.subscribe(settings_.colourTopic, "sensor_msgs/Image", throttle, 1);
  if (!settings_.depthTopic.empty())
    client_.subscribe(settings_.depthTopic, "sensor_msgs/Image", throttle, 1);
  if (!settings_.cameraInfoTopic.empty())
    client_.subscribe(settings_.cameraInfoTopic, "sensor_msgs/CameraInfo", throttle, 1);
  if (!settings_.cloudTopic.empty())
    client_.subscribe(settings_.cloudTopic, "sensor_msgs/PointCloud2", throttle, 1);
}

RosLiveSource::~RosLiveSource() {
  for (const std::string* t : {&settings_.colourTopic, &settings_.depthTopic,
                               &settings_.cameraInfoTopic, &settings_.cloudTopic})
    if (!t->empty()) client_.unsubscribe(*t);
}

std::string RosLiveSource::describe() const {
  std::string s = "live rosbridge topics";
  if (!settings_.colourTopic.empty() && !settings_.depthTopic.empty())
    s += " " + settings_.colourTopic + " + " + settings_.depthTopic;
  if (!settings_.cloudTopic.empty()) s += " cloud " + settings_.cloudTopic;
  if (!settings_.cameraInfoTopic.empty()) s += " (camera info " + settings_.cameraInfoTopic + ")";
  return s + " on " + client_.urlText().toStdString();
}

Result<Frame> RosLiveSource::frame(int index) {
  if (!latest_) return makeError(describe() + ": no frame has arrived yet");
  if (index != 0)
    return makeError(describe() + ": frame " + std::to_string(index) +
                     " does not exist (a live source offers only its newest frame, 0)");
  return *latest_;
}

void RosLiveSource::setBusy(bool busy) {
  busy_ = busy;
  if (busy_ || !pending_) return;
  latest_ = std::move(pending_);
  pending_.reset();
  emit frameReady();
}

void RosLiveSource::onMessage(const std::string& topic, const nlohmann::json& msg) {
  const auto& s = settings_;
  if (!s.colourTopic.empty() && topic == s.colourTopic) onImage(true, msg);
  if (!s.depthTopic.empty() && topic == s.depthTopic) onImage(false, msg);
  if (!s.cameraInfoTopic.empty() && topic == s.cameraInfoTopic) onCameraInfo(msg);
  if (!s.cloudTopic.empty() && topic == s.cloudTopic) onCloud(msg);
}

void RosLiveSource::onImage(bool isColour, const nlohmann::json& msg) {
  const std::string& topic = isColour ? settings_.colourTopic : settings_.depthTopic;
  auto image = decodeImage(msg, topic);
  if (!image) return fail(image.error());
  const int type = image->image.type();
  if (isColour && type != CV_8UC3 && type != CV_8UC1)
    return fail(topic + ": colour topic carries " + image->encoding + ", not a colour image");
  if (!isColour && type != CV_16UC1 && type != CV_32FC1)
    return fail(topic + ": depth topic carries " + image->encoding +
                ", not depth (16UC1 millimetres or 32FC1 metres)");
  auto& mine = isColour ? colours_ : depths_;
  auto& other = isColour ? depths_ : colours_;
  int best = -1;
  double bestDt = std::numeric_limits<double>::infinity();
  for (int i = 0; i < int(other.size()); ++i) {
    const double dt = std::abs(other[size_t(i)].header.stampS - image->header.stampS);
    if (dt <= settings_.pairToleranceS && dt < bestDt) best = i, bestDt = dt;
  }
  if (best < 0) {
    mine.push_back(std::move(*image));
    while (int(mine.size()) > settings_.pairingWindow) mine.pop_front(), ++unpaired_;
    return;
  }
  const RosImage partner = std::move(other[size_t(best)]);
  // Older images than a pair that was made will not be paired any more: streams run forward.
  unpaired_ += std::uint64_t(best) + mine.size();
  other.erase(other.begin(), other.begin() + best + 1);
  mine.clear();
  if (isColour)
    pair(*image, partner);
  else
    pair(partner, *image);
}

void RosLiveSource::pair(const RosImage& colour, const RosImage& depth) {
  const auto K = intrinsics();
  if (!K) {
    ++unpaired_;
    if (!warnedNoInfo_)
      emit statusLine(QString::fromStdString(
          describe() + ": waiting for camera info before colour and depth make a frame"));
    warnedNoInfo_ = true;
    return;
  }
  auto frame = rgbdFrame(colour, depth, *K, settings_.depthScale16U,
                         settings_.colourTopic + " + " + settings_.depthTopic);
  if (!frame) return fail(frame.error());
  offer(std::move(*frame));
}

void RosLiveSource::onCameraInfo(const nlohmann::json& msg) {
  auto info = decodeCameraInfo(msg, settings_.cameraInfoTopic);
  if (!info) return fail(info.error());
  cameraInfo_ = info->K;
}

void RosLiveSource::onCloud(const nlohmann::json& msg) {
  auto cloud = decodePointCloud2(msg, settings_.cloudTopic);
  if (!cloud) return fail(cloud.error());
  const auto K = intrinsics();
  auto frame = cloudFrame(*cloud, K ? &*K : nullptr, settings_.cloudTopic);
  if (!frame) return fail(frame.error());
  frame->timestampS = decodeHeader(msg).stampS;
  offer(std::move(*frame));
}

void RosLiveSource::offer(Frame frame) {
  frame.cameraToBase = settings_.cameraToBase;
  ++received_;
  if (sinceLastFrame_.isValid()) {
    const double dt = std::max<qint64>(1, sinceLastFrame_.restart()) / 1000.0;
    rateHz_ = rateHz_ > 0 ? 0.8 * rateHz_ + 0.2 / dt : 1.0 / dt;
  } else {
    sinceLastFrame_.start();
  }
  if (busy_) {
    if (pending_) ++dropped_;
    pending_ = std::move(frame);
    return;
  }
  latest_ = std::move(frame);
  emit frameReady();
}

void RosLiveSource::fail(const std::string& message) {
  ++errors_;
  lastError_ = QString::fromStdString(message);
  emit error(lastError_);
}

std::optional<Intrinsics> RosLiveSource::intrinsics() const {
  if (cameraInfo_) return cameraInfo_;
  if (settings_.intrinsics.fx > 0 && settings_.intrinsics.fy > 0) return settings_.intrinsics;
  return std::nullopt;
}

}  // namespace gw::link
