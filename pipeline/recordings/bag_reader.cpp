// ROS 1 bags through Debian's rosbag_storage: the bag's index gives every connection and the
// time of every message; a message's bytes are read when a frame needs them. Every exception
// rosbag throws (a truncated or unindexed bag, a bad chunk) becomes an error naming the file.
#include "recordings/recording.h"

#include "core/files.h"

#include <ros/serialization.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <map>
#include <sstream>

namespace gw::recordings {
namespace {

class BagRecording : public Recording {
 public:
  explicit BagRecording(std::string path) : path_(std::move(path)) {}

  Status open() {
    try {
      bag_.open(path_, rosbag::bagmode::Read);
      view_ = std::make_unique<rosbag::View>(bag_);
      std::map<std::string, std::size_t> byTopic;
      for (const rosbag::MessageInstance& m : *view_) {
        auto [it, added] = byTopic.emplace(m.getTopic(), topics_.size());
        if (added) {
          RecordedTopic t;
          t.info.topic = m.getTopic();
          t.info.type = m.getDataType();
          t.kind = kindOfType(t.info.type);
          t.encoding = "ros1";
          topics_.push_back(std::move(t));
          messages_.emplace_back();
        }
        RecordedTopic& t = topics_[it->second];
        t.timesNs.push_back(std::int64_t(m.getTime().toNSec()));
        t.info.messages = int(t.timesNs.size());
        messages_[it->second].push_back(m);
      }
    } catch (const std::exception& e) {
      return makeError(path_ + ": not a readable ROS 1 bag (" + std::string(e.what()) +
                       "; a bag cut short has no index)");
    }
    if (topics_.empty()) return makeError(path_ + ": the bag holds no messages");
    return {};
  }

  const std::string& path() const override { return path_; }
  std::string formatName() const override { return "ROS 1 bag"; }
  const std::vector<RecordedTopic>& topics() const override { return topics_; }

  Result<std::string> message(std::size_t topic, std::size_t index) override {
    if (topic >= messages_.size() || index >= messages_[topic].size())
      return makeError(path_ + ": no such message");
    const rosbag::MessageInstance& m = messages_[topic][index];
    try {
      const std::uint32_t size = m.size();
      std::string bytes(size, '\0');
      ros::serialization::OStream stream(reinterpret_cast<std::uint8_t*>(bytes.data()), size);
      m.write(stream);
      return bytes;
    } catch (const std::exception& e) {
      return makeError(recordName(topic, index) + ": cannot be read (" + e.what() + ")");
    }
  }

 private:
  std::string path_;
  rosbag::Bag bag_;
  std::unique_ptr<rosbag::View> view_;
  std::vector<RecordedTopic> topics_;
  std::vector<std::vector<rosbag::MessageInstance>> messages_;
};

}  // namespace

Result<std::unique_ptr<Recording>> openBag(const std::string& path) {
  if (auto st = checkReadableFile(path, ~0ull); !st) return Error{st.error()};
  auto bag = std::make_unique<BagRecording>(path);
  if (auto st = bag->open(); !st) return Error{st.error()};
  return std::unique_ptr<Recording>(std::move(bag));
}

}  // namespace gw::recordings
