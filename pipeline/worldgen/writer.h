// Writes a synthetic work cell as an ordinary scene input that `perceive`, `plan` and the
// workbench open like real data (DIR/scene.json with rgb.png, 16-bit depth.png and its scale,
// the intrinsics, camera_to_base, labels.png and the object names), optionally a LiDAR scan
// (DIR/lidar.bin, KITTI layout, DIR/scene_lidar.json: the image with the scan, and
// DIR/scene_fused.json: the RGB-D pair with the scan fused in, DIR/lidar_to_camera.json: the
// extrinsic for perceive --lidar-to-camera), and DIR/truth.json with the exact
// ground truth. The same options give the same bytes.
#pragma once

#include "core/result.h"
#include "worldgen/cell.h"
#include "worldgen/render.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

namespace gw::worldgen {

inline constexpr double kDepthScale = 5000.0;   // depth.png value / 5000 = metres (0.2 mm steps)
inline constexpr double kTruthVoxelM = 0.005;   // truth.json keeps one exact surface point per 5 mm voxel

struct WorldgenOptions {
  int task = 1;
  std::uint64_t seed = 0;
  bool kinectNoise = false;
  bool lidar = false;
  LidarSpec lidarSpec = defaultLidar();
  // An object the depth camera cannot see (black or shiny to a structured-light camera): depth.png
  // has no depth on its pixels; its labels, colour and truth stay. With `lidar`, scene_fused.json
  // names the RGB-D pair and the scan, whose points on it the fused frame keeps.
  std::string depthDropout;
};

// truth.json: {"task", "seed", "task_text", "phrasing", "noise", "objects": [{"name", "label",
// "fragile", "pose" (4x4, base frame), "points" ([[x, y, z], ...]: the visible surface, one exact
// point per 5 mm voxel), "reference_point" (the visible surface point nearest the mask's
// centroid: where a perfect marker lies), "grasp_points", "extent" {"min", "max"} (of the
// visible points), "pixels"}], "hook" (top of the stand's hook at the start), "destination",
// "hand", "goal", "reference_plan", "places" [{"name", "point"}], "camera" {...}}.
nlohmann::json truthJson(const WorkCell& cell, const RenderedView& view, bool noisy);

// `image` as a PNG file (compression 3); an error names the path.
Status writePng(const std::string& path, const cv::Mat& image);

Status writeWorkCell(const WorldgenOptions& options, const std::string& dir);
// The same for a cell given whole (options.task and options.seed then only name it).
Status writeCell(const WorkCell& cell, const WorldgenOptions& options, const std::string& dir);

// The cell with `object` moved by `by` in the base frame (its shapes, pose and grasp points; the
// stand's hook with the stand), for scenes that change under a plan. The goal stays; the reference
// plan and the named places were made for the cell before the move, so they are left out (null,
// none): a re-plan derives new ones. An unknown name is an error that lists the cell's objects.
Result<WorkCell> cellWithObjectMoved(WorkCell cell, const std::string& object, const Eigen::Vector3d& by);

}  // namespace gw::worldgen
