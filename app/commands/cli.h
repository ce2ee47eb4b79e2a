// Helpers shared by the subcommands: parsing (the option layer is options.h), the input forms
// of `perceive` (a PCD, an RGB-D pair, an image with a LiDAR scan, or a scene file) and messages.
#pragma once

#include "commands/options.h"
#include "core/frame.h"
#include "core/result.h"
#include "segmentation/segmentation.h"
#include "sensors/frame_format.h"
#include "sensors/scene_description.h"

#include <QCommandLineParser>
#include <QStringList>

#include <memory>
#include <optional>
#include <variant>
#include <string>
#include <vector>

namespace gw::app {

// argv as a QStringList (argv[0] is the command name).
QStringList argumentsOf(int argc, char** argv);

// Parses; on --help prints help and returns 0, on a usage error prints it and returns 2;
// std::nullopt means "go on".
std::optional<int> parseOrExit(QCommandLineParser& parser, const QStringList& args,
                               const char* description);

int fail(const std::string& message);   // prints "groundwork: <message>", returns 1
int usage(const std::string& message);  // prints it with a --help hint, returns 2

// --intrinsics: "fx,fy,cx,cy", or an Open3D intrinsics JSON or ROS camera_info YAML file.
Result<Intrinsics> intrinsicsFrom(const std::string& text);

// Adds --pcd, --rgb, --depth, --depth-scale, --intrinsics, --image, --lidar, --kitti-calib,
// --scene, --frame, --masks, --segmenter, and a recording's --bag, --rgb-topic, --depth-topic, --info-topic,
// --cloud-topic, --time.
void addInputOptions(QCommandLineParser& parser);

// The frames that one input form gives: the frame to perceive, the previous frames (for the
// temporal term), and what the scene file says about objects and masks.
struct LoadedInput {
  Frame frame;
  std::vector<Frame> history;  // oldest first
  std::optional<sensors::SceneDescription> scene;
  std::string masksPath;
  segmentation::ObjectNaming naming;
  std::string segmenter;  // --segmenter (document::makeSegmenter's choice); "" = by the masks
  std::optional<sensors::LidarInput> lidar;  // the input's LiDAR scan and extrinsic, when it has one
};

// Fails with a usage message (isUsageError set) when not exactly one input form is given.
struct InputError {
  std::string message;
  bool isUsageError = false;
};
std::variant<LoadedInput, InputError> loadInput(const QCommandLineParser& parser);

std::vector<const Frame*> historyPointers(const LoadedInput& input);

// The first frame of `paths` opened as the input format `format` of the FrameFormat registry
// (document/input_source.cpp: "pcd", "rgbd", "rgbd-lidar", "kitti", "scene", "recording"), as loadInput opens
// them: the benches' inputs.
Result<Frame> openFrame(const std::string& format, const std::vector<std::string>& paths,
                        const sensors::FormatOptions& options = {});

}  // namespace gw::app
