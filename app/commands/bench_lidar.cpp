// groundwork bench lidar: a LiDAR scan projected into the camera image (projection stage) and scored
// (the confidence map's 16-nearest-neighbour terms for every scan point drawn), one thread.
#include "commands/bench.h"
#include "commands/cli.h"

#include "bench/timing.h"
#include "confidence/confidence.h"
#include "document/input_source.h"
#include "perception/perception.h"
#include "projection/projection.h"
#include "sensors/lidar_input.h"
#include "sensors/frame_format.h"
#include "sensors/scene_description.h"

#include <opencv2/core.hpp>

#include <cmath>
#include <filesystem>

namespace gw::app {

int benchLidar(int argc, char** argv) {
  QCommandLineParser p;
  p.addOptions({{"bin", "LiDAR scan (KITTI .bin, .pcd or .ply); with --scene, the scene's own (the default).", "FILE"},
                {"calib", "KITTI calib.txt (with --image).", "FILE"},
                {"image", "Camera image the scan is projected into (with --calib).", "FILE"},
                {"scene", "A scene file whose input is an image with a LiDAR scan (worldgen's "
                          "scene_lidar.json): its image, scan and calibration.", "FILE"},
                {"repeats", "Timed runs (median reported).", "N", "7"},
                {"out", "Also write the JSON line to this file.", "FILE", "bench_lidar.json"}});
  if (auto code = parseOrExit(p, argumentsOf(argc, argv),
                              "Benchmarks projecting a LiDAR scan into the image and scoring it (one thread)."))
    return *code;
  const auto repeats = integer(p, "repeats", 1, 1000);
  if (!repeats) return usage(repeats.error());
  if (p.isSet("scene") == p.isSet("calib")) return usage("give either --calib FILE --image FILE or --scene FILE");
  if (!p.isSet("scene") && !p.isSet("bin")) return usage("--bin FILE is required with --calib");
  if (p.isSet("calib") && !p.isSet("image")) return usage("--calib needs --image FILE");

  // The input through the registry: a KITTI frame named file by file, or the scene file.
  const bool scene = p.isSet("scene");
  const sensors::FrameFormat* format = document::inputFormats().named(scene ? "scene" : "kitti");
  if (!format) return fail(std::string("no input format '") + (scene ? "scene" : "kitti") + "' in this build");
  const std::vector<std::string> paths =
      scene ? std::vector<std::string>{opt(p, "scene")} : std::vector<std::string>{opt(p, "image"), opt(p, "bin"), opt(p, "calib")};
  auto opened = format->open(paths, {});
  if (!opened) return fail(opened.error());
  if (!opened->lidar || (opened->scene && opened->scene->kind != sensors::SceneInputKind::LidarCamera))
    return fail(opt(p, "scene") + ": its input is not an image with a LiDAR scan");
  const sensors::LidarInput lidar = *opened->lidar;
  if (scene && p.isSet("bin")) {
    std::error_code ec;
    if (!std::filesystem::equivalent(opt(p, "bin"), lidar.scanPath, ec))
      return usage("--bin " + opt(p, "bin") + " is not the scene file's scan (" + lidar.scanPath +
                   "): leave --bin out, or give another scan with --calib and --image");
  }
  cv::setNumThreads(1);
  const bool retained = perception::retainFreedMemoryForStreams();  // scans of a stream, as bench perceive has it
  auto frame = opened->source->frame(0);  // the image, K sized to it, and the scan checked to land in it
  if (!frame) return fail(frame.error());
  auto scan = sensors::loadLidarScan(lidar.scanPath);  // the raw scan again: moving it is part of the timing
  if (!scan) return fail(scan.error());
  const Eigen::Affine3d& lidarToCamera = lidar.calibration.lidarToCamera;

  Frame projected;
  const bench::Timing projection = bench::medianMs(int(*repeats), [&] {
    projected = Frame{};
    projected.bgr = frame->bgr;
    projected.K = frame->K;
    projection::registerCameraPoints(projected, projection::transformPoints(scan->points, lidarToCamera));
  });
  segmentation::Segmentation none;
  none.labels = cv::Mat(projected.height(), projected.width(), CV_32S, cv::Scalar(0));
  confidence::ConfidenceParams params;
  confidence::ConfidenceMap map;
  confidence::computeConfidenceInto(projected, none, {}, params, map);  // warm
  const bench::Timing scoring =
      bench::medianMs(int(*repeats), [&] { confidence::computeConfidenceInto(projected, none, {}, params, map); });
  int scored = 0;
  for (int v = 0; v < map.confidence.rows; ++v)
    for (int u = 0; u < map.confidence.cols; ++u) scored += std::isnan(map.confidence.at<double>(v, u)) ? 0 : 1;

  const nlohmann::json line = {{"bin", lidar.scanPath},
                               {"scan_points", scan->points.size()},
                               {"camera_points", projected.lidarCamera.size()},
                               {"pixels_scored", scored},
                               {"knn", params.knn},
                               {"projection_ms", projection.cpuMs},
                               {"scoring_ms", scoring.cpuMs},
                               {"total_ms", projection.cpuMs + scoring.cpuMs},
                               {"projection_wall_ms", projection.wallMs},
                               {"scoring_wall_ms", scoring.wallMs},
                               {"image", {projected.width(), projected.height()}},
                               {"threads", 1},
                               {"memory", retained ? "freed memory kept for the next scan (retainFreedMemoryForStreams)"
                                                   : "allocator defaults"},
                               {"repeats", *repeats},
                               {"clock", "thread CPU time, medians"}};
  return bench::report(line, opt(p, "out")) ? 0 : 1;
}

}  // namespace gw::app
