// One frame through the perception stages, each timed (wall clock and thread CPU time).
#include "perception/perception.h"

#include "preprocess/preprocess.h"
#include "projection/lookup.h"

#include <chrono>
#include <ctime>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace gw::perception {
namespace {

double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) / 1e6;
}

// Wall-clock and thread CPU time per stage: CPU time is what `bench` reports, since on a shared
// machine wall time also counts the time other processes held the core.
class StageTimer {
 public:
  StageTimer(std::vector<std::pair<std::string, double>>& wall, std::vector<std::pair<std::string, double>>& cpu)
      : wall_(wall), cpu_(cpu) {}
  void lap(const std::string& stage) {
    const auto now = std::chrono::steady_clock::now();
    const double cpuNow = threadCpuMs();
    wall_.emplace_back(stage, std::chrono::duration<double, std::milli>(now - last_).count());
    cpu_.emplace_back(stage, cpuNow - lastCpu_);
    last_ = now;
    lastCpu_ = cpuNow;
  }

 private:
  std::vector<std::pair<std::string, double>>& wall_;
  std::vector<std::pair<std::string, double>>& cpu_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
  double lastCpu_ = threadCpuMs();
};

}  // namespace

bool retainFreedMemoryForStreams() {
#if defined(__GLIBC__)
  // Setting the thresholds also turns off glibc's own adjustment of them.
  return mallopt(M_MMAP_THRESHOLD, 32 << 20) == 1 && mallopt(M_TRIM_THRESHOLD, 512 << 20) == 1;
#else
  return false;
#endif
}

void runConfidenceAndMarkers(PerceptionResult& result, const std::vector<const Frame*>& history,
                             const confidence::ConfidenceParams& params, bool reference) {
  result.confidenceParams = params;
  result.historyFrames = static_cast<int>(history.size());
  if (reference && !result.frame.fromLidar())
    result.confidence = confidence::computeConfidenceReference(result.frame, result.segmentation, history, params);
  else
    confidence::computeConfidenceInto(result.frame, result.segmentation, history, params, result.confidence);
  result.markers = markers::synthesizeMarkers(result.frame, result.segmentation, result.confidence);
  result.annotated = markers::renderAnnotatedImage(result.frame, result.markers);
}

Status runPerceptionInto(Frame frame, const std::vector<const Frame*>& history, segmentation::Segmenter& segmenter,
                         const PerceptionOptions& options, PerceptionResult& result) {
  result.timingsMs.clear();
  result.cpuTimingsMs.clear();
  StageTimer timer(result.timingsMs, result.cpuTimingsMs);
  if (options.equalizeColour) frame.bgr = preprocess::equalizeColour(frame.bgr);
  preprocess::filterDepth(frame, options.minDepthM, options.maxDepthM > 0 ? options.maxDepthM : 1e9);
  if (projection::validPointCount(frame) == 0)
    return makeError(frame.source + ": no 3D point left within the depth limits");
  timer.lap("preprocess");

  auto segmentation = segmenter.segment(frame);
  if (!segmentation) return Error{segmentation.error()};
  result.segmentation = std::move(*segmentation);
  result.segmenterName = segmenter.name();
  timer.lap("segmentation");

  if (options.ground != GroundRemoval::None) {
    auto ground = options.ground == GroundRemoval::ConeCells ? preprocess::removeGroundConeCells(frame)
                                                             : preprocess::removeGroundRansac(frame);
    if (!ground) return Error{ground.error()};
    timer.lap("ground_removal");
  }

  result.frame = std::move(frame);
  result.confidenceParams = options.confidence;
  result.historyFrames = static_cast<int>(history.size());
  confidence::computeConfidenceInto(result.frame, result.segmentation, history, options.confidence, result.confidence);
  timer.lap("confidence");
  result.markers = markers::synthesizeMarkers(result.frame, result.segmentation, result.confidence);
  timer.lap("markers");
  result.annotated = markers::renderAnnotatedImage(result.frame, result.markers);
  result.heatmap = markers::renderConfidenceHeatmap(result.frame, result.confidence);
  timer.lap("render");
  result.cloudBase = preprocess::exportCloud(result.frame, options.cloudLeafM);
  timer.lap("cloud");
  return {};
}

Result<PerceptionResult> runPerception(Frame frame, const std::vector<const Frame*>& history,
                                       segmentation::Segmenter& segmenter, const PerceptionOptions& options) {
  PerceptionResult result;
  auto status = runPerceptionInto(std::move(frame), history, segmenter, options, result);
  if (!status) return Error{status.error()};
  return result;
}

}  // namespace gw::perception
