// A recording played as frames: colour + depth image topics paired by time (each colour message
// with the nearest depth message within kPairToleranceS; colour messages without one are not
// frames), with the camera info nearest in time; or a PointCloud2 topic, one frame per message.
// Times are the recording's (a bag's receive time, MCAP's log time). The camera's pose comes
// from /tf and /tf_static: the chain from the image's frame_id up to the root of its tree, taken
// as the robot base (identity when the recording has no transforms).
#pragma once

#include "recordings/message_codecs.h"
#include "recordings/recording.h"
#include "sensors/frame_source.h"

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace gw::recordings {

constexpr double kPairToleranceS = 0.02;

// The topics the frames are made from: those `asked` names (checked against the recording's
// topics and their types), the rest chosen from the message types: colour = the first image
// topic (raw before compressed, then by name) whose name does not say "depth", depth = the first
// that does, camera info = the one
// sharing the longest name prefix with the colour topic; a cloud topic when asked for, or when
// the recording has no colour and depth pair.
Result<sensors::TopicChoice> chooseTopics(const Recording& recording, const sensors::TopicChoice& asked);

class RecordingSource : public sensors::FrameSource {
 public:
  static Result<std::unique_ptr<RecordingSource>> create(std::shared_ptr<Recording> recording,
                                                         const sensors::TopicChoice& asked);

  std::string describe() const override;
  int frameCount() const override { return int(frames_.size()); }
  double frameRateHz() const override;
  Result<Frame> frame(int index) override;
  double frameTimeS(int index) const override;
  const sensors::TopicChoice& chosen() const { return chosen_; }

 private:
  static constexpr std::size_t kNone = std::size_t(-1);
  struct Plan {
    std::size_t main = 0, depth = kNone, info = kNone;  // message indices
    std::int64_t timeNs = 0;
  };
  RecordingSource(std::shared_ptr<Recording> recording, sensors::TopicChoice chosen);
  Status plan();
  Result<Frame> readFrame(const Plan& p);
  Result<Eigen::Isometry3d> cameraToBase(const std::string& frameId, double stampS);

  std::shared_ptr<Recording> rec_;
  sensors::TopicChoice chosen_;
  std::size_t mainTopic_ = kNone, depthTopic_ = kNone, infoTopic_ = kNone;
  bool cloudMode_ = false;
  std::vector<Plan> frames_;
  std::optional<std::vector<Transform>> transforms_;  // every /tf and /tf_static edge, read once
  std::mutex mutex_;  // the recording's file is read from one thread at a time
};

}  // namespace gw::recordings
