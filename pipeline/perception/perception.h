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

namespace gw::perception {

enum class GroundRemoval { None, ConeCells, Ransac };

struct PerceptionOptions {
  confidence::ConfidenceParams confidence;
  bool equalizeColour = false;        // histogram-equalise the image sent to the model
  double minDepthM = 0.05;            // points nearer than this, or
  double maxDepthM = 0;               // farther than this (0 = no limit), are dropped
  GroundRemoval ground = GroundRemoval::None;  // after segmentation, before confidence
  double cloudLeafM = 0.01;           // voxel size of the exported base-frame cloud
};

struct PerceptionResult {
  Frame frame;
  segmentation::Segmentation segmentation;
  confidence::ConfidenceMap confidence;
  std::vector<markers::ObjectMarker> markers;
  cv::Mat annotated;  // the image for the VLM
  cv::Mat heatmap;    // confidence heatmap with colour bar
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloudBase;  // voxel-sampled points, robot base frame
  std::vector<std::pair<std::string, double>> timingsMs;  // stage -> milliseconds, in order
  std::vector<std::pair<std::string, double>> cpuTimingsMs;  // the same, this thread's CPU time
  std::string segmenterName;
  confidence::ConfidenceParams confidenceParams;  // as used for `confidence`
  int historyFrames = 0;              // previous frames the temporal term saw
};

// `history` holds the previous frames of a sequence, oldest first, for the temporal term.
Result<PerceptionResult> runPerception(Frame frame, const std::vector<const Frame*>& history,
                                       segmentation::Segmenter& segmenter, const PerceptionOptions& options);

// The same for the next frame of a stream, into `result`: the confidence map's five frame-size
// buffers (12 MB at 640x480) are reused when the size is unchanged and no one else holds them, as
// fresh ones would cost a page fault per 4 KiB on every frame. On error `result` is unspecified.
Status runPerceptionInto(Frame frame, const std::vector<const Frame*>& history, segmentation::Segmenter& segmenter,
                         const PerceptionOptions& options, PerceptionResult& result);

// Keeps the memory that a frame frees for the next one (glibc: freed blocks of any size up to
// 32 MiB stay in the heap instead of going back to the system). Otherwise every frame's fresh
// multi-megabyte images and buffers cost a page fault per 4 KiB, about half of a 640x480 frame's
// CPU time on a virtual machine. For a process that perceives a stream (the workbench, the
// benchmarks); the heap then stays at its peak size. Returns false where it is not supported.
bool retainFreedMemoryForStreams();

// The part after segmentation (confidence map, markers, annotated image): what `bench perceive`
// times. `reference` selects the plain reference confidence computation.
void runConfidenceAndMarkers(PerceptionResult& result, const std::vector<const Frame*>& history,
                             const confidence::ConfidenceParams& params, bool reference = false);

// scene.json: weights, objects with markers, candidates and entropy terms, frames, timings.
nlohmann::json sceneJson(const PerceptionResult& result, const std::string& cloudFileName);

// Writes annotated.png, confidence.png, scene.json, cloud_base.pcd and objects_base.pcd (each
// object's mask points, voxel-sampled, labelled with its label; scene.json names it as
// object_points) into `dir`.
Status writePerceptionOutputs(const PerceptionResult& result, const std::string& dir);

}  // namespace gw::perception
