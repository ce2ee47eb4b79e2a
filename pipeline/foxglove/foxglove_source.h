// Live frames from a Foxglove WebSocket server (foxglove_bridge for ROS 2, or any server of the
// protocol): the channels of the asked topics are subscribed as soon as they are advertised,
// their messages (cdr, ros1 or json encoded sensor_msgs Image, CompressedImage, CameraInfo,
// PointCloud2) decoded as recordings' and rosbridge's are, and made into frames under the live
// sources' pairing and hold-and-drop policy (transport/live_source.h).
#pragma once

#include "foxglove/foxglove_client.h"
#include "transport/live_source.h"

#include <cstdint>
#include <set>
#include <string>
#include <vector>

namespace gw::foxglove {

class FoxgloveLiveSource : public transport::LiveFrameSource {
  Q_OBJECT

 public:
  // `client` must outlive the source; it may be connected already or later.
  explicit FoxgloveLiveSource(FoxgloveClient& client, transport::LiveTopics topics = {},
                              QObject* parent = nullptr);
  ~FoxgloveLiveSource() override;

  std::string describe() const override;
  // The asked topics that are subscribed now.
  std::vector<std::string> subscribedTopics() const;

 private:
  enum class Role { Colour, Depth, Info, Cloud };
  struct Wanted {
    Role role;
    std::string topic;
    std::uint32_t subscription = 0;
    std::uint64_t refusedChannel = 0;  // the channel last refused (its encoding or schema), 0: none
    bool reportedMissing = false;
  };

  void onChannels();
  Status usable(const Channel& channel, Role role) const;
  void onMessage(const Channel& channel, std::uint64_t logTimeNs, const QByteArray& payload);
  void decode(const Wanted& w, const Channel& channel, const std::string& payload);
  std::string channelName(const Channel& channel) const;

  FoxgloveClient& client_;
  std::vector<Wanted> wanted_;
};

}  // namespace gw::foxglove
