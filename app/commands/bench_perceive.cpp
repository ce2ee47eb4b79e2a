// groundwork bench perceive: the whole frame of any input perceive opens, after decoding (everything `perceive` does after
// reading the file), stage by stage, on one thread; the confidence map against the plain
// reference; and, on the same frame in the same process, the peer pipelines (PCL's unorganized
// one, today's reference, and Open3D's when built with it), with ratios and whether the objects
// found agree. The peers are compiled only into groundwork-bench-peers (GW_BENCH_PEERS), which the
// groundwork executable hands `--peers` to: no other command loads Open3D.
#include "commands/bench.h"
#include "commands/cli.h"
#include "commands/locations.h"

#include "bench/peer.h"
#include "bench/timing.h"
#include "document/input_source.h"
#include "perception/perception.h"
#include "projection/fusion.h"
#include "projection/projection.h"
#include "sensors/lidar_input.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cstring>
#include <cstdio>
#include <map>
#include <variant>

namespace gw::app {
namespace {

using nlohmann::json;

#ifdef GW_BENCH_PEERS
// Same count, and every object has one in the other list within `toleranceM` (greedy, nearest).
bool objectsAgree(const std::vector<Eigen::Vector3d>& ours, std::vector<Eigen::Vector3d> theirs, double toleranceM) {
  if (ours.size() != theirs.size()) return false;
  for (const auto& c : ours) {
    auto best = std::min_element(theirs.begin(), theirs.end(), [&](const auto& a, const auto& b) {
      return (a - c).norm() < (b - c).norm();
    });
    if (best == theirs.end() || (*best - c).norm() > toleranceM) return false;
    theirs.erase(best);
  }
  return true;
}
#endif

json centroidsJson(const std::vector<Eigen::Vector3d>& centroids) {
  json out = json::array();
  for (const auto& c : centroids) out.push_back({c.x(), c.y(), c.z()});
  return out;
}

struct GroundworkFigures {
  double frameMs = 0;
  std::map<std::string, double> stagesMs;
  perception::PerceptionResult last;
};

GroundworkFigures timeGroundwork(const Frame& frame, int repeats, segmentation::Segmenter& segmenter) {
  GroundworkFigures g;
  std::map<std::string, std::vector<double>> stages;
  std::vector<double> frames;
  perception::PerceptionResult result;  // one per stream: each frame reuses the previous frame's buffers
  for (int i = 0; i <= repeats; ++i) {  // the first run warms caches and is not counted
    Frame copy = frame;
    const double cpu0 = bench::threadCpuMs();
    if (!perception::runPerceptionInto(std::move(copy), {}, segmenter, perception::PerceptionOptions{}, result)) continue;
    const json scene = perception::sceneJson(result, "cloud_base.pcd");
    const double total = bench::threadCpuMs() - cpu0;
    if (i == 0) continue;
    frames.push_back(total);
    for (const auto& [stage, ms] : result.cpuTimingsMs) stages[stage].push_back(ms);
    if (i == repeats) g.last = result;
  }
  g.frameMs = bench::median(frames);
  for (auto& [stage, values] : stages) g.stagesMs[stage] = bench::median(values);
  return g;
}

// RGB-D + LiDAR: the scan of a fused input and its extrinsic, as the opened input names them (the
// rgbd-lidar format of --rgb ... --lidar, or a scene file's).
struct FusedScan {
  std::vector<Eigen::Vector3f> points;  // scan frame
  Eigen::Affine3d lidarToCamera = Eigen::Affine3d::Identity();
};

Result<FusedScan> fusedScan(const LoadedInput& input) {
  if (!input.lidar) return makeError(input.frame.source + ": a fused frame, but its input names no LiDAR scan");
  auto scan = sensors::loadLidarScan(input.lidar->scanPath);
  if (!scan) return Error{scan.error()};
  return FusedScan{std::move(scan->points), input.lidar->calibration.lidarToCamera};
}

int markerCount(const perception::PerceptionResult& r) {
  return static_cast<int>(std::count_if(r.markers.begin(), r.markers.end(), [](const auto& m) { return m.hasMarker(); }));
}

// The fused frame against each sensor alone, on the same cell: the fused frame's time is the
// fusion (the scan moved into the camera frame, projected, filled in and densified) plus its
// perception; the LiDAR-only frame's the registration plus its perception; the RGB-D-only frame's
// its perception (back-projecting the depth image is decoding, for it and the fused frame alike).
json timeFusion(const Frame& fused, const FusedScan& scan, int repeats, segmentation::Segmenter& segmenter,
                const GroundworkFigures& g) {
  const Frame depthOnly = projection::depthOnlyFrame(fused);
  projection::FusionStats stats;
  const bench::Timing fuse = bench::medianMs(repeats, [&] {
    Frame f = depthOnly;
    f.xyz = depthOnly.xyz.clone();
    stats = projection::fuseLidarIntoDepth(f, projection::transformPoints(scan.points, scan.lidarToCamera));
  });
  const bench::Timing registerScan = bench::medianMs(repeats, [&] {
    const Frame f = projection::lidarOnlyFrame(depthOnly, projection::transformPoints(scan.points, scan.lidarToCamera));
    static_cast<void>(f);
  });
  const GroundworkFigures rgbd = timeGroundwork(depthOnly, repeats, segmenter);
  const GroundworkFigures lidar = timeGroundwork(
      projection::lidarOnlyFrame(depthOnly, projection::transformPoints(scan.points, scan.lidarToCamera)), repeats, segmenter);
  return {{"fused_frame_ms", fuse.cpuMs + g.frameMs},
          {"fuse_ms", fuse.cpuMs},
          {"fused_perception_ms", g.frameMs},
          {"rgbd_only_frame_ms", rgbd.frameMs},
          {"lidar_only_frame_ms", registerScan.cpuMs + lidar.frameMs},
          {"lidar_register_ms", registerScan.cpuMs},
          {"note", "fused_frame_ms = fuse_ms + fused_perception_ms (this line's frame_ms); lidar_only_frame_ms = "
                   "lidar_register_ms + its perception; rgbd_only_frame_ms = its perception"},
          {"scan_points", scan.points.size()},
          {"landed_points", stats.landedPoints},
          {"pixels", {{"depth", stats.depthPixels}, {"lidar", stats.lidarPixels},
                      {"lidar_densified", stats.densifiedPixels}, {"occluded_scan_points", stats.occludedPoints}}},
          {"objects_with_marker", {{"fused", markerCount(g.last)}, {"rgbd_only", markerCount(rgbd.last)},
                                   {"lidar_only", markerCount(lidar.last)}}}};
}

#ifdef GW_BENCH_PEERS
// One peer: each stage's median, the groups' sums, the frame (its segmentation and cloud plus
// Groundwork's confidence, markers and render, which the peers have no counterpart for).
json timePeer(bench::PeerPipeline& peer, int repeats, const GroundworkFigures& g,
              const std::vector<Eigen::Vector3d>& ourObjects) {
  json stages = json::object(), groups = {{"segmentation", 0.0}, {"cloud", 0.0}};
  for (auto& stage : peer.stages()) {
    stage.run();  // warm
    const double ms = bench::medianMs(repeats, stage.run).cpuMs;
    stages[stage.name] = ms;
    groups[stage.group] = groups[stage.group].get<double>() + ms;
  }
  double shared = 0;
  for (const char* s : {"preprocess", "confidence", "markers", "render"})
    if (g.stagesMs.count(s)) shared += g.stagesMs.at(s);
  groups["confidence"] = g.stagesMs.count("confidence") ? g.stagesMs.at("confidence") : 0.0;
  const std::vector<Eigen::Vector3d> found = peer.objectCentroids();
  const double frameMs = shared + groups["segmentation"].get<double>() + groups["cloud"].get<double>();
  return {{"frame_ms", frameMs},
          {"stages_ms", groups},
          {"calls_ms", stages},
          {"objects", found.size()},
          {"centroids_camera", centroidsJson(found)},
          {"cloud_points", peer.cloudPoints()},
          {"agree", objectsAgree(ourObjects, found, 0.01)},
          {"ratio_frame", frameMs / std::max(g.frameMs, 1e-9)}};
}
#endif

}  // namespace

int benchPerceive(int argc, char** argv) {
#ifndef GW_BENCH_PEERS
  if (std::any_of(argv, argv + argc, [](const char* a) { return std::strcmp(a, "--peers") == 0; }))
    return handOver("groundwork-bench-peers");
#endif
  QCommandLineParser p;
  addInputOptions(p);  // any input perceive opens, with its masks or segmenter
  p.addOptions({{"repeats", "Timed runs per implementation (median reported).", "N", "7"},
                {"weights", "Confidence weights preset or l1,l2,l3,l4.", "W", "default"},
                {"peers", "Also run PCL's unorganized pipeline and Open3D's on the same frame."},
                {"out", "Also write the JSON line to this file.", "FILE", "bench_perceive.json"}});
  // Without an input: the bundled sample's PCD (installed with Groundwork, or the source tree's).
  QStringList args = argumentsOf(argc, argv);
  static const QStringList kInputs = {"--pcd", "--rgb", "--scene", "--bag", "--lidar", "--image"};
  const bool anyInput = std::any_of(args.begin(), args.end(), [](const QString& a) {
    return std::any_of(kInputs.begin(), kInputs.end(), [&](const QString& i) { return a == i || a.startsWith(i + "="); });
  });
  if (!anyInput && !samplePcd().empty()) args << "--pcd" << QString::fromStdString(samplePcd());
  if (auto code = parseOrExit(p, args,
                              "Benchmarks one frame's perception stage by stage (one thread), the "
                              "confidence map against its reference and, with --peers, PCL and Open3D."))
    return *code;
  const auto repeatsOption = integer(p, "repeats", 1, 1000);
  if (!repeatsOption) return usage(repeatsOption.error());
  const int repeats = int(*repeatsOption);
  auto weights = confidence::parseWeights(opt(p, "weights"));
  if (!weights) return usage(weights.error());

  cv::setNumThreads(1);  // the targets are for one thread
  const bool retained = perception::retainFreedMemoryForStreams();  // frames of a stream, as the workbench runs them
  if (p.isSet("pcd") && p.value("pcd").isEmpty()) return usage("--pcd FILE: the file name is empty");
  auto loaded = loadInput(p);
  if (auto* e = std::get_if<InputError>(&loaded)) return e->isUsageError ? usage(e->message) : fail(e->message);
  const LoadedInput& input = std::get<LoadedInput>(loaded);
  const Frame* frame = &input.frame;
  if (p.isSet("peers") && frame->fromLidar())
    return usage("--peers compares segmenters of an organized RGB-D frame; " + frame->source + " is a LiDAR scan");
  auto segmenter = document::makeSegmenter(input.segmenter, input.masksPath, input.naming, {});
  if (!segmenter) return fail(segmenter.error());

  GroundworkFigures g = timeGroundwork(*frame, repeats, **segmenter);
  if (g.last.segmentation.labels.empty()) {
    auto s = (*segmenter)->segment(*frame);
    return fail(s ? "perception failed on " + frame->source : s.error());
  }

  // The confidence map alone, fast (buffers reused, as in a stream) against the plain reference.
  confidence::ConfidenceParams params;
  params.weights = *weights;
  const std::vector<const Frame*> noHistory;
  confidence::ConfidenceMap fast, reference;
  const Frame& f = g.last.frame;
  confidence::computeConfidenceInto(f, g.last.segmentation, noHistory, params, fast);
  const bench::Timing fastT =
      bench::medianMs(repeats, [&] { confidence::computeConfidenceInto(f, g.last.segmentation, noHistory, params, fast); });
  const bench::Timing referenceT = bench::medianMs(
      std::max(1, repeats / 2), [&] { reference = confidence::computeConfidenceReference(f, g.last.segmentation, noHistory, params); });
  const double diff = confidence::maxAbsDifference(fast.confidence, reference.confidence);

  const std::vector<Eigen::Vector3d> ours = bench::maskCentroids3d(f, g.last.segmentation);
  json stages = json::object();
  for (const auto& [stage, ms] : g.stagesMs) stages[stage] = ms;
  json line = {{"input", frame->source},
               {"pcd", frame->source},  // the earlier name of input
               {"frame_ms", g.frameMs},
               {"stages_ms", stages},
               {"confidence_ms", fastT.cpuMs},
               {"fast_ms", fastT.cpuMs},  // the earlier name of confidence_ms
               {"segmentation_ms", g.stagesMs.count("segmentation") ? g.stagesMs.at("segmentation") : 0.0},
               {"reference_ms", referenceT.cpuMs},
               {"ratio", referenceT.cpuMs / std::max(fastT.cpuMs, 1e-9)},
               {"max_abs_diff", diff},
               {"confidence_wall_ms", fastT.wallMs},
               {"reference_wall_ms", referenceT.wallMs},
               {"objects", ours.size()},
               {"centroids_camera", centroidsJson(ours)},
               {"cloud_points", g.last.cloudBase ? g.last.cloudBase->size() : 0},
               {"pixels", frame->width() * frame->height()},
               {"threads", 1},
               {"memory", retained ? "freed memory kept for the next frame (retainFreedMemoryForStreams)"
                                   : "allocator defaults"},
               {"repeats", repeats},
               {"clock", "thread CPU time, medians"}};
  if (projection::isFusedFrame(*frame)) {
    // RGB-D + LiDAR: the fused frame beside each sensor alone.
    auto scan = fusedScan(input);
    if (!scan) return fail(scan.error());
    line["fusion"] = timeFusion(*frame, *scan, repeats, **segmenter, g);
    line["max_abs_diff_note"] =
        "a fused frame's fast map has each sensor's noise in H3, the reference has none: they differ on LiDAR pixels";
  }
#ifdef GW_BENCH_PEERS
  if (p.isSet("peers")) {
    const segmentation::TabletopParams tabletop;
    const double leaf = perception::PerceptionOptions{}.cloudLeafM;
    json peers = json::object();
    auto pcl = bench::makePclPeer(*frame, tabletop, leaf);
    peers["pcl"] = timePeer(*pcl, repeats, g, ours);
#ifdef GW_HAVE_OPEN3D
    auto open3d = bench::makeOpen3dPeer(*frame, tabletop, leaf);
    peers["open3d"] = timePeer(*open3d, repeats, g, ours);
#else
    peers["open3d"] = {{"skipped", "built without Open3D (install libopen3d-dev and reconfigure)"}};
    std::fprintf(stderr, "bench perceive: the Open3D peer is skipped: built without Open3D\n");
#endif
    line["peers"] = peers;
  }
#endif
  return bench::report(line, opt(p, "out")) ? 0 : 1;
}

}  // namespace gw::app
