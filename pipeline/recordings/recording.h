// A recording (a ROS 1 bag or a ROS 2 MCAP file) as the frame sources see it: its topics with the
// time of every message, and each message's serialized bytes on demand. The containers
// (bag_reader, mcap_reader) only find messages; message_codecs turns the bytes into images,
// camera infos, clouds and transforms, whatever the container.
#pragma once

#include "core/result.h"
#include "sensors/frame_format.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace gw::recordings {

// The message types frames are made from.
enum class MessageKind { Image, CompressedImage, CameraInfo, PointCloud2, Transforms, Other };
// "sensor_msgs/Image" (ROS 1) and "sensor_msgs/msg/Image" (ROS 2) alike.
MessageKind kindOfType(const std::string& type);

struct RecordedTopic {
  sensors::TopicInfo info;
  MessageKind kind = MessageKind::Other;
  std::string encoding;              // "ros1" or "cdr" (an MCAP channel may hold others)
  std::vector<std::int64_t> timesNs;  // the recording's time of each message, in file order
};

class Recording {
 public:
  virtual ~Recording() = default;
  virtual const std::string& path() const = 0;
  virtual std::string formatName() const = 0;  // "ROS 1 bag", "MCAP"
  virtual const std::vector<RecordedTopic>& topics() const = 0;
  // The serialized bytes of message `index` of topic `topic` (indices into topics()).
  virtual Result<std::string> message(std::size_t topic, std::size_t index) = 0;

  // "<file>: <topic> message <index>", for errors about one record.
  std::string recordName(std::size_t topic, std::size_t index) const;
};

// A file's extension decides the container: .bag or .mcap.
Result<std::unique_ptr<Recording>> openRecording(const std::string& path);

Result<std::unique_ptr<Recording>> openBag(const std::string& path);
Result<std::unique_ptr<Recording>> openMcap(const std::string& path);

}  // namespace gw::recordings
