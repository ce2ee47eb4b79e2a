#include "commands/cli.h"
#include "core/numbers.h"

#include "document/input_source.h"
#include "sensors/frame_source.h"
#include "sensors/intrinsics_io.h"
#include "sensors/lidar_input.h"
#include "sensors/pcd_input.h"
#include "sensors/rgbd_input.h"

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
}

namespace {

Result<Intrinsics> intrinsicsFrom(const std::string& text) {
  if (text.find(',') != std::string::npos) return sensors::parseIntrinsics(text);
  return sensors::loadIntrinsicsFile(text);
}

Result<double> positiveNumber(const std::string& text, const std::string& what) {
  if (const auto v = parseDouble(text); v && *v > 0) return *v;
  return makeError(what + ": expected a positive number, got '" + text + "'");
}

std::variant<LoadedInput, InputError> fromScene(const QCommandLineParser& p) {
  auto scene = sensors::loadSceneDescription(opt(p, "scene"));
  if (!scene) return InputError{scene.error()};
  auto source = sensors::makeFrameSource(*scene);
  const int count = source->frameCount();
  int index = count - 1;
  if (p.isSet("frame")) {
    auto picked = integer(p, "frame", 0, count - 1);
    if (!picked) return InputError{picked.error(), true};
    index = int(*picked);
  }
  LoadedInput in;
  for (int i = 0; i <= index; ++i) {
    auto frame = source->frame(i);
    if (!frame) return InputError{frame.error()};
    if (i < index) in.history.push_back(std::move(*frame));
    else in.frame = std::move(*frame);
  }
  in.masksPath = scene->masksPath;
  for (const auto& o : scene->objects) in.naming.known.push_back({o.label, o.name, o.fragile});
  in.scene = std::move(*scene);
  return in;
}

// A recording through the format registry; --frame N or --time T picks the frame, and up to
// document::kHistoryFrames before it are the temporal term's history.
std::variant<LoadedInput, InputError> fromRecording(const QCommandLineParser& p) {
  if (p.isSet("frame") && p.isSet("time")) return InputError{"give --frame or --time, not both", true};
  sensors::FormatOptions options;
  options.topics = {opt(p, "rgb-topic"), opt(p, "depth-topic"), opt(p, "info-topic"), opt(p, "cloud-topic")};
  auto opened = document::openInput({opt(p, "bag")}, options);
  if (!opened) return InputError{opened.error()};
  const int count = opened->source->frameCount();
  int index = 0;
  if (p.isSet("frame")) {
    auto picked = integer(p, "frame", 0, count - 1);
    if (!picked) return InputError{picked.error(), true};
    index = int(*picked);
  } else if (p.isSet("time")) {
    auto t = number(p, "time", 0, 1e9);
    if (!t) return InputError{t.error(), true};
    for (int i = 1; i < count; ++i)
      if (std::abs(opened->source->frameTimeS(i) - *t) < std::abs(opened->source->frameTimeS(index) - *t))
        index = i;
  }
  LoadedInput in;
  for (int i = std::max(0, index - document::kHistoryFrames); i <= index; ++i) {
    auto frame = opened->source->frame(i);
    if (!frame) return InputError{frame.error()};
    if (i < index) in.history.push_back(std::move(*frame));
    else in.frame = std::move(*frame);
  }
  return in;
}

}  // namespace

std::variant<LoadedInput, InputError> loadInput(const QCommandLineParser& p) {
  const int forms = (p.isSet("pcd") ? 1 : 0) + (p.isSet("rgb") || p.isSet("depth") ? 1 : 0) +
                    (p.isSet("image") || p.isSet("lidar") ? 1 : 0) + (p.isSet("scene") ? 1 : 0) +
                    (p.isSet("bag") ? 1 : 0);
  if (forms != 1)
    return InputError{"give exactly one input: --pcd FILE | --rgb FILE --depth FILE --depth-scale S "
                      "--intrinsics K | --image FILE --lidar FILE --kitti-calib FILE | --scene FILE | "
                      "--bag FILE",
                      true};
  if (p.isSet("masks") && p.isSet("segmenter")) return InputError{"give --masks or --segmenter, not both", true};
  std::variant<LoadedInput, InputError> result;
  if (p.isSet("scene")) {
    result = fromScene(p);
  } else if (p.isSet("bag")) {
    result = fromRecording(p);
  } else {
    LoadedInput in;
    Result<Frame> frame = makeError("no input");
    if (p.isSet("pcd")) {
      frame = sensors::loadOrganizedPcd(opt(p, "pcd"));
    } else if (p.isSet("rgb")) {
      if (!p.isSet("depth") || !p.isSet("depth-scale") || !p.isSet("intrinsics"))
        return InputError{"--rgb needs --depth, --depth-scale and --intrinsics", true};
      auto scale = positiveNumber(opt(p, "depth-scale"), "--depth-scale");
      if (!scale) return InputError{scale.error(), true};
      auto K = intrinsicsFrom(opt(p, "intrinsics"));
      if (!K) return InputError{K.error()};
      frame = sensors::loadRgbd(opt(p, "rgb"), opt(p, "depth"), *scale, *K);
    } else {
      if (!p.isSet("image") || !p.isSet("lidar") || !p.isSet("kitti-calib"))
        return InputError{"--image needs --lidar and --kitti-calib", true};
      auto calib = sensors::loadKittiCalib(opt(p, "kitti-calib"));
      if (!calib) return InputError{calib.error()};
      frame = sensors::loadLidarCamera(opt(p, "image"), opt(p, "lidar"), *calib);
    }
    if (!frame) return InputError{frame.error()};
    in.frame = std::move(*frame);
    result = std::move(in);
  }
  if (auto* in = std::get_if<LoadedInput>(&result); in && p.isSet("masks")) in->masksPath = opt(p, "masks");
  if (auto* in = std::get_if<LoadedInput>(&result); in && p.isSet("segmenter")) in->segmenter = opt(p, "segmenter");
  return result;
}

std::vector<const Frame*> historyPointers(const LoadedInput& input) {
  std::vector<const Frame*> out;
  for (const auto& f : input.history) out.push_back(&f);
  return out;
}

}  // namespace gw::app
