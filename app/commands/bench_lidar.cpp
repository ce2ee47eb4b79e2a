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
#include "sensors/scene_description.h"

#include <opencv2/core.hpp>

#include <cmath>

namespace gw::app {

int benchLidar(int argc, char** argv) {
  QCommandLineParser p;
  p.addOptions({{"bin", "LiDAR scan (KITTI .bin, .pcd or .ply).", "FILE"},
                {"calib", "KITTI calib.txt (with --image).", "FILE"},
                {"image", "Camera image the scan is projected into (with --calib).", "FILE"},
                {"scene", "A scene file whose input is an image with a LiDAR scan (worldgen's "
                          "scene_lidar.json): its image and calibration.", "FILE"},
                {"repeats", "Timed runs (median reported).", "N", "7"},
                {"out", "Also write the JSON line to this file.", "FILE", "bench_lidar.json"}});
  if (auto code = parseOrExit(p, argumentsOf(argc, argv),
                              "Benchmarks projecting a LiDAR scan into the image and scoring it (one thread)."))
    return *code;
  const auto repeats = integer(p, "repeats", 1, 1000);
  if (!repeats) return usage(repeats.error());
  if (!p.isSet("bin")) return usage("--bin FILE is required");
  if (p.isSet("scene") == p.isSet("calib")) return usage("give either --calib FILE --image FILE or --scene FILE");

  std::string imagePath;
  sensors::LidarCalibration calib;
  if (p.isSet("scene")) {
    const sensors::FrameFormat* format = document::inputFormats().named("scene");
    auto opened = format ? format->open({opt(p, "scene")}, {}) : Result<sensors::OpenedFrames>(makeError("no scene format"));
    if (!opened) return fail(opened.error());
    const auto& scene = opened->scene;
    if (!scene || scene->kind != sensors::SceneInputKind::LidarCamera)
      return fail(opt(p, "scene") + ": its input is not an image with a LiDAR scan");
    imagePath = scene->imagePath;
    calib = scene->lidarCalibration;
  } else {
    if (!p.isSet("image")) return usage("--calib needs --image FILE");
    auto c = sensors::loadKittiCalib(opt(p, "calib"));
    if (!c) return fail(c.error());
    calib = *c;
    imagePath = opt(p, "image");
  }
  cv::setNumThreads(1);
  const bool retained = perception::retainFreedMemoryForStreams();  // scans of a stream, as bench perceive has it
  auto frame = sensors::loadLidarCamera(imagePath, opt(p, "bin"), calib);  // checks it all once
  if (!frame) return fail(frame.error());
  auto scan = sensors::loadLidarScan(opt(p, "bin"));
  if (!scan) return fail(scan.error());

  Frame projected;
  const bench::Timing projection = bench::medianMs(int(*repeats), [&] {
    projected = Frame{};
    projected.bgr = frame->bgr;
    projected.K = frame->K;
    projection::registerCameraPoints(projected, projection::transformPoints(scan->points, calib.lidarToCamera));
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

  const nlohmann::json line = {{"bin", opt(p, "bin")},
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
