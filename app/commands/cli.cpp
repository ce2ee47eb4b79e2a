#include "commands/cli.h"
#include "core/numbers.h"

#include "document/input_source.h"
#include "sensors/frame_source.h"
#include "sensors/frame_format.h"
#include "sensors/intrinsics_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <variant>

namespace gw::app {

QStringList argumentsOf(int argc, char** argv) {
  QStringList args;
  for (int i = 0; i < argc; ++i) args << QString::fromLocal8Bit(argv[i]);
  return args;
}

std::optional<int> parseOrExit(QCommandLineParser& parser, const QStringList& args,
                               const char* description) {
  parser.setApplicationDescription(QString::fromUtf8(description));
  parser.addHelpOption();
  if (!parser.parse(args)) return usage(parser.errorText().toStdString());
  if (parser.isSet(QStringLiteral("help"))) {
    std::printf("%s", parser.helpText().toLocal8Bit().constData());
    return 0;
  }
  if (!parser.positionalArguments().isEmpty())
    return usage("unexpected argument '" + parser.positionalArguments().first().toStdString() + "'");
  return std::nullopt;
}

int fail(const std::string& message) {
  std::fprintf(stderr, "groundwork: %s\n", message.c_str());
  return 1;
}

int usage(const std::string& message) {
  std::fprintf(stderr, "groundwork: %s (see --help)\n", message.c_str());
  return 2;
}

void addInputOptions(QCommandLineParser& p) {
  p.addOptions({
      {"pcd", "An organized colour PCD (x y z rgb/rgba).", "FILE"},
      {"rgb", "Colour image of an RGB-D pair.", "FILE"},
      {"depth", "16-bit depth image of an RGB-D pair.", "FILE"},
      {"depth-scale", "Depth units per metre (TUM 5000, Redwood 1000).", "S"},
      {"intrinsics", "fx,fy,cx,cy, an Open3D intrinsics JSON file or a ROS camera_info YAML.", "K"},
      {"image", "Camera image for a LiDAR scan.", "FILE"},
      {"lidar", "LiDAR scan: KITTI .bin, PCD or PLY.", "FILE"},
      {"kitti-calib", "KITTI calib.txt (P2, R0_rect, Tr_velo_to_cam).", "FILE"},
      {"scene", "Scene description JSON (see docs/formats.md).", "FILE"},
      {"frame", "Frame to perceive (default: a scene sequence's last, a recording's first).", "N"},
      {"bag", "A recording: ROS 1 bag (.bag) or ROS 2 MCAP (.mcap).", "FILE"},
      {"rgb-topic", "Recording: the colour image topic (default: chosen by message type).", "T"},
      {"depth-topic", "Recording: the depth image topic.", "T"},
      {"info-topic", "Recording: the CameraInfo topic.", "T"},
      {"cloud-topic", "Recording: a PointCloud2 topic, instead of colour and depth.", "T"},
      {"time", "Recording: perceive the frame nearest this many seconds from its first.", "T"},
      {"masks", "Object masks: a label image (PNG, 0 = background, k = object k), a COCO-style JSON "
                "(RLE or polygons, category names), a folder of one PNG per object (file name = "
                "name) or KITTI label_2.txt.", "FILE"},
      {"segmenter", "Segment with onnx:MODEL.onnx[:CLASSES.txt], a YOLOv8-seg instance-segmentation "
                    "network exported to ONNX (object names from CLASSES.txt, one a line; else "
                    "class_K), instead of the masks or the built-in tabletop segmenter.", "S"},
  });
  // RGB-D + LiDAR in one frame: --rgb --depth --depth-scale --intrinsics with --lidar and its extrinsic.
  p.addOptions({
      {"lidar-to-camera", "With --rgb ... --lidar: the LiDAR-to-camera extrinsic, a JSON 4x4 matrix or "
                          "{\"lidar_to_camera\": matrix} (or give --kitti-calib).", "FILE"},
  });
}

Result<Intrinsics> intrinsicsFrom(const std::string& text) {
  if (text.find(',') != std::string::npos) return sensors::parseIntrinsics(text);
  return sensors::loadIntrinsicsFile(text);
}

namespace {

Result<double> positiveNumber(const std::string& text, const std::string& what) {
  if (const auto v = parseDouble(text); v && *v > 0) return *v;
  return makeError(what + ": expected a positive number, got '" + text + "'");
}

// What the input options name: a format of the registry (document/input_source.cpp), the paths
// it opens and what it needs besides them.
struct NamedInput {
  std::string format;
  std::vector<std::string> paths;
  sensors::FormatOptions options;
};

std::variant<NamedInput, InputError> namedInput(const QCommandLineParser& p) {
  NamedInput in;
  if (p.isSet("scene")) {
    in.format = "scene", in.paths = {opt(p, "scene")};
  } else if (p.isSet("bag")) {
    if (p.isSet("frame") && p.isSet("time")) return InputError{"give --frame or --time, not both", true};
    in.format = "recording", in.paths = {opt(p, "bag")};
    in.options.topics = {opt(p, "rgb-topic"), opt(p, "depth-topic"), opt(p, "info-topic"), opt(p, "cloud-topic")};
  } else if (p.isSet("pcd")) {
    in.format = "pcd", in.paths = {opt(p, "pcd")};
  } else if (p.isSet("rgb") || p.isSet("depth")) {
    if (!p.isSet("rgb") || !p.isSet("depth") || !p.isSet("depth-scale") || !p.isSet("intrinsics"))
      return InputError{"--rgb needs --depth, --depth-scale and --intrinsics", true};
    auto scale = positiveNumber(opt(p, "depth-scale"), "--depth-scale");
    if (!scale) return InputError{scale.error(), true};
    auto K = intrinsicsFrom(opt(p, "intrinsics"));
    if (!K) return InputError{K.error()};
    in.format = "rgbd", in.paths = {opt(p, "rgb"), opt(p, "depth")};
    in.options.depthScale = *scale, in.options.K = *K;
    if (p.isSet("lidar")) {  // the scan fused in (sensors/fused_input.h); the format tells the extrinsic by its name
      if (p.isSet("lidar-to-camera") == p.isSet("kitti-calib"))
        return InputError{"--rgb with --lidar needs exactly one of --lidar-to-camera FILE.json and --kitti-calib FILE", true};
      const bool json = p.isSet("lidar-to-camera");
      const std::string extrinsic = opt(p, json ? "lidar-to-camera" : "kitti-calib");
      if ((sensors::lowerExtension(extrinsic) == ".json") != json)
        return InputError{json ? "--lidar-to-camera names a JSON file (.json), got '" + extrinsic + "'"
                               : "--kitti-calib names a KITTI calibration (calib.txt or its folder), not a JSON "
                                 "file: give a JSON matrix as --lidar-to-camera",
                          true};
      in.format = "rgbd-lidar", in.paths.push_back(opt(p, "lidar")), in.paths.push_back(extrinsic);
    } else if (p.isSet("lidar-to-camera")) {
      return InputError{"--lidar-to-camera goes with --lidar", true};
    }
  } else {
    if (!p.isSet("image") || !p.isSet("lidar") || !p.isSet("kitti-calib"))
      return InputError{"--image needs --lidar and --kitti-calib", true};
    in.format = "kitti", in.paths = {opt(p, "image"), opt(p, "lidar"), opt(p, "kitti-calib")};
  }
  return in;
}

// The frame to perceive: --frame N (a scene sequence or a recording), --time T (a recording: the
// frame nearest T seconds from its first); else a scene sequence's last frame, any other's first.
std::variant<int, InputError> frameIndex(const QCommandLineParser& p, const std::string& format,
                                         const sensors::FrameSource& source) {
  const int count = source.frameCount();
  if (format != "scene" && format != "recording") return 0;
  if (p.isSet("frame")) {
    auto picked = integer(p, "frame", 0, count - 1);
    if (!picked) return InputError{picked.error(), true};
    return int(*picked);
  }
  if (format == "recording" && p.isSet("time")) {
    auto t = number(p, "time", 0, 1e9);
    if (!t) return InputError{t.error(), true};
    int index = 0;
    for (int i = 1; i < count; ++i)
      if (std::abs(source.frameTimeS(i) - *t) < std::abs(source.frameTimeS(index) - *t)) index = i;
    return index;
  }
  return format == "scene" ? count - 1 : 0;
}

}  // namespace

std::variant<LoadedInput, InputError> loadInput(const QCommandLineParser& p) {
  const int forms = (p.isSet("pcd") ? 1 : 0) + (p.isSet("rgb") || p.isSet("depth") ? 1 : 0) +
                    (p.isSet("image") || (p.isSet("lidar") && !p.isSet("rgb")) ? 1 : 0) + (p.isSet("scene") ? 1 : 0) +
                    (p.isSet("bag") ? 1 : 0);
  if (forms != 1)
    return InputError{"give exactly one input: --pcd FILE | --rgb FILE --depth FILE --depth-scale S "
                      "--intrinsics K [--lidar FILE --lidar-to-camera FILE] | --image FILE --lidar FILE "
                      "--kitti-calib FILE | --scene FILE | "
                      "--bag FILE",
                      true};
  if (p.isSet("masks") && p.isSet("segmenter")) return InputError{"give --masks or --segmenter, not both", true};
  auto named = namedInput(p);
  if (auto* e = std::get_if<InputError>(&named)) return *e;
  const NamedInput& input = std::get<NamedInput>(named);
  const sensors::FrameFormat* format = document::inputFormats().named(input.format);
  if (!format) return InputError{"no input format '" + input.format + "' in this build"};
  auto opened = format->open(input.paths, input.options);
  if (!opened) return InputError{opened.error()};
  auto picked = frameIndex(p, input.format, *opened->source);
  if (auto* e = std::get_if<InputError>(&picked)) return *e;
  const int index = std::get<int>(picked);
  // A scene sequence's frames before it are all history; a recording's, the last few.
  const int first = input.format == "scene" ? 0 : std::max(0, index - document::kHistoryFrames);
  LoadedInput in;
  for (int i = first; i <= index; ++i) {
    auto frame = opened->source->frame(i);
    if (!frame) return InputError{frame.error()};
    if (i < index) in.history.push_back(std::move(*frame));
    else in.frame = std::move(*frame);
  }
  in.masksPath = opened->masksPath;
  for (const auto& o : opened->objects) in.naming.known.push_back({o.label, o.name, o.fragile});
  in.scene = std::move(opened->scene);
  in.lidar = std::move(opened->lidar);
  if (p.isSet("masks")) in.masksPath = opt(p, "masks");
  if (p.isSet("segmenter")) in.segmenter = opt(p, "segmenter");
  return in;
}

Result<Frame> openFrame(const std::string& formatName, const std::vector<std::string>& paths,
                        const sensors::FormatOptions& options) {
  const sensors::FrameFormat* format = document::inputFormats().named(formatName);
  if (!format) return makeError("no input format '" + formatName + "' in this build");
  auto opened = format->open(paths, options);
  if (!opened) return Error{opened.error()};
  return opened->source->frame(0);
}

std::vector<const Frame*> historyPointers(const LoadedInput& input) {
  std::vector<const Frame*> out;
  for (const auto& f : input.history) out.push_back(&f);
  return out;
}

}  // namespace gw::app
