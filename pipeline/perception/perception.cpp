#include "perception/perception.h"

#include "preprocess/preprocess.h"
#include "registration/lookup.h"

#include <chrono>

namespace gw {
namespace {

class StageTimer {
 public:
  explicit StageTimer(std::vector<std::pair<std::string, double>>& out) : out_(out) {}
  void lap(const std::string& stage) {
    const auto now = std::chrono::steady_clock::now();
    out_.emplace_back(stage, std::chrono::duration<double, std::milli>(now - last_).count());
    last_ = now;
  }

 private:
  std::vector<std::pair<std::string, double>>& out_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace

void runConfidenceAndMarkers(PerceptionResult& result, const std::vector<const Frame*>& history,
                             const ConfidenceParams& params, bool reference) {
  result.confidenceParams = params;
  result.historyFrames = static_cast<int>(history.size());
  if (reference && !result.frame.fromLidar())
    result.confidence = computeConfidenceReference(result.frame, result.segmentation, history, params);
  else
    computeConfidenceInto(result.frame, result.segmentation, history, params, result.confidence);
  result.markers = synthesizeMarkers(result.frame, result.segmentation, result.confidence);
  result.annotated = renderAnnotatedImage(result.frame, result.markers);
}

Result<PerceptionResult> runPerception(Frame frame, const std::vector<const Frame*>& history,
                                       Segmenter& segmenter, const PerceptionOptions& options) {
  PerceptionResult result;
  StageTimer timer(result.timingsMs);
  if (options.equalizeColour) frame.bgr = equalizeColour(frame.bgr);
  filterDepth(frame, options.minDepthM, options.maxDepthM > 0 ? options.maxDepthM : 1e9);
  if (validPointCount(frame) == 0)
    return makeError(frame.source + ": no 3D point left within the depth limits");
  timer.lap("preprocess");

  auto segmentation = segmenter.segment(frame);
  if (!segmentation) return Error{segmentation.error()};
  result.segmentation = std::move(*segmentation);
  result.segmenterName = segmenter.name();
  timer.lap("segmentation");

  if (options.ground != GroundRemoval::None) {
    auto ground = options.ground == GroundRemoval::ConeCells ? removeGroundConeCells(frame)
                                                             : removeGroundRansac(frame);
    if (!ground) return Error{ground.error()};
    timer.lap("ground_removal");
  }

  result.frame = std::move(frame);
  result.confidenceParams = options.confidence;
  result.historyFrames = static_cast<int>(history.size());
  result.confidence = computeConfidence(result.frame, result.segmentation, history, options.confidence);
  timer.lap("confidence");
  result.markers = synthesizeMarkers(result.frame, result.segmentation, result.confidence);
  timer.lap("markers");
  result.annotated = renderAnnotatedImage(result.frame, result.markers);
  result.heatmap = renderConfidenceHeatmap(result.frame, result.confidence);
  timer.lap("render");
  result.cloudBase = removeStatisticalOutliers(voxelSample(result.frame, options.cloudLeafM, true));
  timer.lap("cloud");
  return result;
}

}  // namespace gw
