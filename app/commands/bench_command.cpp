// groundwork bench perceive: times the perception of one frame after segmentation (confidence map
// for every pixel, markers, annotated image) with the fast and the reference implementation in
// the same run, one thread, and prints one JSON line.
#include "commands/cli.h"
#include "commands/commands.h"

#include "perception/perception.h"
#include "sensors/pcd_input.h"

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <functional>

namespace gw::app {
namespace {

// Median of the thread's CPU time and of wall-clock time over `repeats` runs. CPU time is the
// primary figure: on a shared 2-core machine, wall time also counts the time other processes
// held the core, which says nothing about this code.
struct Timing {
  double cpuMs = 0, wallMs = 0;
};

double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

Timing medianMs(int repeats, const std::function<void()>& work) {
  std::vector<double> cpu, wall;
  for (int i = 0; i < repeats; ++i) {
    const double cpu0 = threadCpuMs();
    const auto start = std::chrono::steady_clock::now();
    work();
    wall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    cpu.push_back(threadCpuMs() - cpu0);
  }
  std::sort(cpu.begin(), cpu.end());
  std::sort(wall.begin(), wall.end());
  return {cpu[cpu.size() / 2], wall[wall.size() / 2]};
}

int benchPerceive(int argc, char** argv) {
  QCommandLineParser p;
  p.addOptions({{"pcd", "Organized colour PCD to perceive.", "FILE"},
                {"repeats", "Timed runs per implementation (median reported).", "N", "7"},
                {"weights", "Confidence weights preset or l1,l2,l3,l4.", "W", "default"}});
  if (auto code = parseOrExit(p, argumentsOf(argc, argv),
                              "Benchmarks confidence + markers + annotated image, fast vs reference."))
    return *code;
  if (!p.isSet("pcd")) return usage("--pcd FILE is required");
  bool ok = false;
  const int repeats = p.value("repeats").toInt(&ok);
  if (!ok || repeats < 1 || repeats > 1000) return usage("--repeats: expected 1..1000");
  auto weights = parseWeights(p.value("weights").toStdString());
  if (!weights) return usage(weights.error());

  cv::setNumThreads(1);  // the targets are for one thread
  auto frame = loadOrganizedPcd(p.value("pcd").toStdString());
  if (!frame) return fail(frame.error());
  TabletopSegmenter segmenter;
  PerceptionResult fast, reference;
  fast.frame = reference.frame = *frame;
  std::string segError;
  const Timing segmentation = medianMs(std::max(1, repeats / 2), [&] {
    auto s = segmenter.segment(*frame);
    if (s) fast.segmentation = reference.segmentation = *s;
    else segError = s.error();
  });
  if (!segError.empty()) return fail(segError);

  ConfidenceParams params;
  params.weights = *weights;
  const std::vector<const Frame*> noHistory;
  runConfidenceAndMarkers(fast, noHistory, params, false);  // warm caches and allocations
  runConfidenceAndMarkers(reference, noHistory, params, true);
  const Timing fastT = medianMs(repeats, [&] { runConfidenceAndMarkers(fast, noHistory, params, false); });
  const Timing referenceT =
      medianMs(repeats, [&] { runConfidenceAndMarkers(reference, noHistory, params, true); });

  const double diff = maxAbsDifference(fast.confidence.confidence, reference.confidence.confidence);
  nlohmann::json line = {{"fast_ms", fastT.cpuMs},
                         {"reference_ms", referenceT.cpuMs},
                         {"ratio", referenceT.cpuMs / fastT.cpuMs},
                         {"max_abs_diff", diff},
                         {"segmentation_ms", segmentation.cpuMs},
                         {"fast_wall_ms", fastT.wallMs},
                         {"reference_wall_ms", referenceT.wallMs},
                         {"segmentation_wall_ms", segmentation.wallMs},
                         {"pixels", frame->width() * frame->height()},
                         {"objects", fast.markers.size()},
                         {"threads", 1},
                         {"repeats", repeats}};
  std::printf("%s\n", line.dump().c_str());
  return 0;
}

}  // namespace

int runBench(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) != "perceive") {
    std::fprintf(stderr, "usage: groundwork bench perceive --pcd FILE [--repeats N]\n");
    return 2;
  }
  return benchPerceive(argc - 1, argv + 1);
}

}  // namespace gw::app
