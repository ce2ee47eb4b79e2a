// ROS 1 bags (.bag) and ROS 2 MCAP recordings (.mcap) as one FrameFormat: the recording's topics
// are listed, the frames are made from the topics the options name (or the defaults that
// recording_source.h describes).
#pragma once

#include "sensors/frame_format.h"

namespace gw::recordings {

class RecordingFormat : public sensors::FrameFormat {
 public:
  std::string name() const override { return "recording"; }
  std::string description() const override { return "a recording (.bag, .mcap)"; }
  bool supports(const std::vector<std::string>& paths) const override;
  Result<sensors::OpenedFrames> open(const std::vector<std::string>& paths,
                            const sensors::FormatOptions& options) const override;
};

}  // namespace gw::recordings
