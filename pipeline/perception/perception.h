// Perception: runs one frame through the stages, from registered sensor data to the prompt
// images and the scene description that the model prompts and the verifier read.
#pragma once

#include "confidence/confidence.h"
#include "core/frame.h"
#include "markers/markers.h"
#include "segmentation/segmentation.h"

#include <nlohmann/json.hpp>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace gw {

enum class GroundRemoval { None, ConeCells, Ransac };

struct PerceptionOptions {
  ConfidenceParams confidence;
  bool equalizeColour = false;        // histogram-equalise the image sent to the model
  double minDepthM = 0.05;            // points nearer than this, or
  double maxDepthM = 0;               // farther than this (0 = no limit), are dropped
  GroundRemoval ground = GroundRemoval::None;  // after segmentation, before confidence
  double cloudLeafM = 0.01;           // voxel size of the exported base-frame cloud
};

struct PerceptionResult {
  Frame frame;
  Segmentation segmentation;
  ConfidenceMap confidence;
  std::vector<ObjectMarker> markers;
  cv::Mat annotated;  // the image for the VLM
  cv::Mat heatmap;    // confidence heatmap with colour bar
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloudBase;  // voxel-sampled points, robot base frame
  std::vector<std::pair<std::string, double>> timingsMs;  // stage -> milliseconds, in order
  std::vector<std::pair<std::string, double>> cpuTimingsMs;  // the same, this thread's CPU time
  std::string segmenterName;
  ConfidenceParams confidenceParams;  // as used for `confidence`
  int historyFrames = 0;              // previous frames the temporal term saw
};

// `history` holds the previous frames of a sequence, oldest first, for the temporal term.
Result<PerceptionResult> runPerception(Frame frame, const std::vector<const Frame*>& history,
                                       Segmenter& segmenter, const PerceptionOptions& options);

// The part after segmentation (confidence map, markers, annotated image): what `bench perceive`
// times. `reference` selects the plain reference confidence computation.
void runConfidenceAndMarkers(PerceptionResult& result, const std::vector<const Frame*>& history,
                             const ConfidenceParams& params, bool reference = false);

// scene.json: weights, objects with markers, candidates and entropy terms, frames, timings.
nlohmann::json sceneJson(const PerceptionResult& result, const std::string& cloudFileName);

// Writes annotated.png, confidence.png, scene.json and cloud_base.pcd into `dir`.
Status writePerceptionOutputs(const PerceptionResult& result, const std::string& dir);

}  // namespace gw
