// Live frames from ROS camera topics through rosbridge: colour + depth images paired by stamp
// with their camera info, or PointCloud2 clouds, under the live sources' hold-and-drop policy
// (transport/live_source.h).
#pragma once

#include <QObject>
#include <string>

#include "transport/live_source.h"
#include "rosbridge/rosbridge_client.h"

namespace gw::rosbridge {

struct RosLiveSourceSettings : transport::LiveTopics {
  int throttleRateMs = 0;  // asks rosbridge to send at most one message per this interval
  // Images and clouds come as CBOR (their bytes raw; see RosbridgeClient::Compression): a
  // 640x480 colour and depth pair is 1.5 MB of bytes instead of 2 MB of base64 JSON text that
  // must be converted, lexed and decoded. Off for a rosbridge older than 0.11 (2018). Camera
  // info always comes as JSON (rosbridge's CBOR conversion has no case for its fixed arrays).
  bool cbor = true;
};

class RosLiveSource : public transport::LiveFrameSource {
  Q_OBJECT

 public:
  // `client` must outlive the source.
  explicit RosLiveSource(RosbridgeClient& client, RosLiveSourceSettings settings = {},
                         QObject* parent = nullptr);
  ~RosLiveSource() override;

  std::string describe() const override;
  const RosLiveSourceSettings& settings() const { return settings_; }

 private:
  void onMessage(const std::string& topic, const nlohmann::json& msg);

  RosbridgeClient& client_;
  RosLiveSourceSettings settings_;
};

}  // namespace gw::rosbridge
