// Input formats behind one interface (as Tiled's MapFormat): each format says whether it takes
// the paths an operator gave (a drop, File > Open, a command line) and opens them as a
// FrameSource. A new format is one class in its own file and one line where the registry is
// filled (document/input_source.cpp); nothing else names formats.
#pragma once

#include "core/frame.h"
#include "core/result.h"
#include "sensors/frame_source.h"
#include "sensors/scene_description.h"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gw::sensors {

// The streams of a recording the frames are made from ("" = the format's default choice).
struct TopicChoice {
  std::string rgb, depth, info, cloud;
  bool empty() const { return rgb.empty() && depth.empty() && info.empty() && cloud.empty(); }
};

// One topic of a recording, as the Frames panel lists it.
struct TopicInfo {
  std::string topic;
  std::string type;  // "sensor_msgs/Image", "sensor_msgs/msg/Image", ...
  int messages = 0;
};

// What a format needs besides the paths.
struct FormatOptions {
  // An RGB-D pair of image files (the TUM defaults).
  double depthScale = 5000;
  Intrinsics K{525.0, 525.0, 319.5, 239.5, 0, 0};
  // A recording: which topics make the frames.
  TopicChoice topics;
};

// The LiDAR scan of an input that has one (a KITTI frame, an RGB-D pair with a scan, a scene file
// naming a scan): its file and how it reaches the camera, for a bench that times that step itself.
struct LidarInput {
  std::string scanPath;
  LidarCalibration calibration;  // lidarToCamera and its source file; K the camera's it projects into
};

struct OpenedFrames {
  std::shared_ptr<FrameSource> source;
  std::optional<SceneDescription> scene;  // a scene file, parsed whole
  std::string masksPath;                  // a label image, or KITTI's label_2.txt
  std::vector<SceneObject> objects;       // names the scene file gives
  std::string task;                       // the scene file's task; "" when it has none
  std::vector<TopicInfo> topics;          // a recording's topics (empty for files)
  TopicChoice chosen;                     // the topics the frames are made from
  std::optional<LidarInput> lidar;        // the scan, for inputs that have one
};

class FrameFormat {
 public:
  virtual ~FrameFormat() = default;
  // Short and stable: "scene", "pcd", "rgbd", "kitti", "recording", ...
  virtual std::string name() const = 0;
  // For the list of what can be opened: "an organized PCD (.pcd)".
  virtual std::string description() const = 0;
  // Whether these paths are this format's, from their names (and folder contents) only.
  virtual bool supports(const std::vector<std::string>& paths) const = 0;
  // Why paths that look almost like this format's are refused ("" when they do not): a colour
  // image without its depth image, say.
  virtual std::string refusal(const std::vector<std::string>& /*paths*/) const { return {}; }
  // Opens and checks the input; the frames are read later, one at a time.
  virtual Result<OpenedFrames> open(const std::vector<std::string>& paths,
                                    const FormatOptions& options) const = 0;
};

class FormatRegistry {
 public:
  void add(std::unique_ptr<FrameFormat> format) { formats_.push_back(std::move(format)); }
  // The first format that supports the paths (in the order they were added), or an error that
  // says why the paths are refused and what can be opened.
  Result<const FrameFormat*> find(const std::vector<std::string>& paths) const;
  const FrameFormat* named(const std::string& name) const;
  const std::vector<std::unique_ptr<FrameFormat>>& formats() const { return formats_; }

 private:
  std::vector<std::unique_ptr<FrameFormat>> formats_;
};

// The lower-cased extension of a path, with its dot (".pcd").
std::string lowerExtension(const std::string& path);

}  // namespace gw::sensors
