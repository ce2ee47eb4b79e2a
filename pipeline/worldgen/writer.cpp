#include "worldgen/writer.h"
#include "core/json_limits.h"

#include "core/files.h"
#include "core/json_geometry.h"

#include "core/image_codecs.h"

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstring>
#include <map>
#include <tuple>

namespace gw::worldgen {

namespace {

nlohmann::json rounded(const Eigen::Vector3d& p, double scale = 1e4) {
  return nlohmann::json::array({std::round(p.x() * scale) / scale, std::round(p.y() * scale) / scale,
                                std::round(p.z() * scale) / scale});
}

nlohmann::json matrixJson(const Eigen::Isometry3d& t) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 4; ++c) row.push_back(std::round(t.matrix()(r, c) * 1e9) / 1e9);
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

Status writePng(const std::string& path, const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  try {
    if (!gw::image::imencode(".png", image, bytes, {cv::IMWRITE_PNG_COMPRESSION, 3}))
      return makeError(path + ": could not encode the PNG image");
  } catch (const cv::Exception& e) {
    return makeError(path + ": could not encode the PNG image: " + e.what());
  }
  return writeFile(path, std::string(bytes.begin(), bytes.end()));
}

nlohmann::json truthJson(const WorkCell& cell, const RenderedView& view, bool noisy) {
  using nlohmann::json;
  const int w = view.labels.cols, h = view.labels.rows;
  json objects = json::array();
  for (const auto& o : cell.objects) {
    double su = 0, sv = 0;
    long count = 0;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = Eigen::Vector3d::Constant(-1e9);
    json points = json::array();
    std::map<std::tuple<long, long, long>, bool> voxels;
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        if (view.labels.at<unsigned char>(v, u) != o.label) continue;
        const Eigen::Vector3d& p = view.basePoints[static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u)];
        su += u, sv += v, ++count;
        lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
        const auto key = std::make_tuple(std::lround(std::floor(p.x() / kTruthVoxelM)), std::lround(std::floor(p.y() / kTruthVoxelM)),
                                         std::lround(std::floor(p.z() / kTruthVoxelM)));
        if (voxels.emplace(key, true).second) points.push_back(rounded(p));
      }
    json entry = {{"name", o.name}, {"label", o.label}, {"fragile", o.fragile}, {"pose", matrixJson(o.pose)},
                  {"pixels", count}, {"points", points}};
    json grasps = json::array();
    for (const auto& g : o.graspPoints) grasps.push_back(rounded(g));
    entry["grasp_points"] = grasps;
    if (count > 0) {
      const double cu = su / static_cast<double>(count), cv = sv / static_cast<double>(count);
      double best = 1e18;
      Eigen::Vector3d reference = Eigen::Vector3d::Zero();
      for (int v = 0; v < h; ++v)
        for (int u = 0; u < w; ++u) {
          if (view.labels.at<unsigned char>(v, u) != o.label) continue;
          const double d = (u - cu) * (u - cu) + (v - cv) * (v - cv);
          if (d < best) best = d, reference = view.basePoints[static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u)];
        }
      entry["reference_point"] = rounded(reference);
      entry["extent"] = {{"min", rounded(lo)}, {"max", rounded(hi)}};
    } else {
      entry["reference_point"] = nullptr;
      entry["extent"] = nullptr;
    }
    objects.push_back(entry);
  }
  json places = json::array();
  for (const auto& p : cell.places) places.push_back({{"name", p.name}, {"point", rounded(p.point)}});
  const Camera& c = cell.camera;
  return {{"task", cell.task},
          {"seed", cell.seed},
          {"task_text", cell.taskText},
          {"phrasing", cell.phrasing},
          {"noise", noisy ? "kinect" : "none"},
          {"objects", objects},
          {"hook", rounded(cell.hook)},
          {"destination", cell.destination ? rounded(*cell.destination) : json()},
          {"hand", cell.hand ? rounded(*cell.hand) : json()},
          {"goal", cell.goal},
          {"reference_plan", cell.referencePlan},
          {"places", places},
          {"camera", {{"width", c.width}, {"height", c.height}, {"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx}, {"cy", c.cy},
                      {"camera_to_base", matrixJson(c.cameraToBase)}}}};
}

Status writeWorkCell(const WorldgenOptions& options, const std::string& dir) {
  using nlohmann::json;
  if (options.task < 1 || options.task > 4) return makeError("worldgen: the task must be 1, 2, 3 or 4, not " + std::to_string(options.task));
  return writeCell(makeWorkCell(options.task, options.seed), options, dir);
}

Result<WorkCell> cellWithObjectMoved(WorkCell cell, const std::string& object, const Eigen::Vector3d& by) {
  const int k = cell.find(object);
  if (k < 0) {
    std::string names;
    for (const auto& o : cell.objects) names += (names.empty() ? "" : ", ") + o.name;
    return makeError("worldgen: no object named '" + object + "' in the cell (it has " + names + ")");
  }
  if (!by.allFinite()) return makeError("worldgen: the move of '" + object + "' is not a finite vector");
  Eigen::Isometry3d move = Eigen::Isometry3d::Identity();
  move.translation() = by;
  CellObject& o = cell.objects[static_cast<size_t>(k)];
  for (Shape& s : o.shapes) s = s.transformed(move);
  o.pose = move * o.pose;
  for (Eigen::Vector3d& g : o.graspPoints) g += by;
  if (o.name == "stand") cell.hook += by;
  cell.referencePlan = nullptr;  // made for the cell before the move
  cell.places.clear();            // some are about the moved object
  return cell;
}

Status writeCell(const WorkCell& cell, const WorldgenOptions& options, const std::string& dir) {
  using nlohmann::json;
  if (auto st = ensureDirectory(dir); !st) return st;
  RenderedView view = renderView(cell, {options.kinectNoise, options.seed});
  if (!options.depthDropout.empty()) {
    const int k = cell.find(options.depthDropout);
    if (k < 0) {
      std::string names;
      for (const auto& o : cell.objects) names += (names.empty() ? "" : ", ") + o.name;
      return makeError("worldgen: --depth-dropout: no object named '" + options.depthDropout + "' in the cell (it has " +
                       names + ")");
    }
    const int label = cell.objects[static_cast<size_t>(k)].label;
    view.depth.setTo(0.0f, view.labels == label);
  }
  cv::Mat depth16(view.depth.rows, view.depth.cols, CV_16U);
  for (int v = 0; v < view.depth.rows; ++v)
    for (int u = 0; u < view.depth.cols; ++u)
      depth16.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(
          std::min(65535.0, std::max(0.0, std::round(static_cast<double>(view.depth.at<float>(v, u)) * kDepthScale))));
  for (const auto& [name, image] : {std::pair<const char*, const cv::Mat*>{"rgb.png", &view.bgr},
                                    {"depth.png", &depth16},
                                    {"labels.png", &view.labels}})
    if (auto st = writePng(dir + "/" + name, *image); !st) return st;
  const Camera& c = cell.camera;
  json objects = json::array();
  for (const auto& o : cell.objects) objects.push_back({{"label", o.label}, {"name", o.name}, {"fragile", o.fragile}});
  const std::string name = "worldgen task " + std::to_string(cell.task) + " seed " + std::to_string(cell.seed) +
                           (options.kinectNoise ? " (kinect noise)" : "");
  json scene = {{"name", name},
                {"camera_to_base", matrixJson(c.cameraToBase)},
                {"input", {{"rgb", "rgb.png"}, {"depth", "depth.png"}, {"depth_scale", kDepthScale},
                           {"intrinsics", {c.fx, c.fy, c.cx, c.cy}}}},
                {"masks", "labels.png"},
                {"objects", objects},
                {"task", cell.taskText}};
  if (auto st = writeFile(dir + "/scene.json", dumpLenient(scene, 2) + "\n"); !st) return st;
  json truth = truthJson(cell, view, options.kinectNoise);
  truth["depth_dropout"] = options.depthDropout.empty() ? json() : json(options.depthDropout);
  if (options.lidar) {
    const LidarScan scan = scanLidar(cell, options.lidarSpec);
    std::string bytes(scan.points.size() * 4 * sizeof(float), '\0');
    for (std::size_t i = 0; i < scan.points.size(); ++i) std::memcpy(&bytes[i * 4 * sizeof(float)], scan.points[i].data(), 4 * sizeof(float));
    if (auto st = writeFile(dir + "/lidar.bin", bytes); !st) return st;
    const Eigen::Isometry3d lidarToCamera = c.cameraToBase.inverse() * options.lidarSpec.sensorToBase;
    json lidarScene = scene;
    lidarScene["name"] = name + " (lidar)";
    lidarScene["input"] = {{"image", "rgb.png"}, {"lidar", "lidar.bin"}, {"intrinsics", {c.fx, c.fy, c.cx, c.cy}},
                           {"lidar_to_camera", matrixJson(lidarToCamera)}};
    if (auto st = writeFile(dir + "/scene_lidar.json", dumpLenient(lidarScene, 2) + "\n"); !st) return st;
    if (auto st = writeFile(dir + "/lidar_to_camera.json",
                            dumpLenient(json{{"lidar_to_camera", matrixJson(lidarToCamera)}}, 2) + "\n");
        !st)
      return st;
    json fusedScene = scene;
    fusedScene["name"] = name + " (rgb-d + lidar)";
    fusedScene["input"]["lidar"] = "lidar.bin";
    fusedScene["input"]["lidar_to_camera"] = matrixJson(lidarToCamera);
    if (auto st = writeFile(dir + "/scene_fused.json", dumpLenient(fusedScene, 2) + "\n"); !st) return st;
    truth["lidar"] = {{"file", "lidar.bin"}, {"points", scan.points.size()}, {"beams", options.lidarSpec.beams},
                      {"columns", options.lidarSpec.columns},
                      {"elevation_deg", {options.lidarSpec.minElevationDeg, options.lidarSpec.maxElevationDeg}},
                      {"sensor_to_base", matrixJson(options.lidarSpec.sensorToBase)}};
  }
  return writeFile(dir + "/truth.json", dumpLenient(truth, 1) + "\n");
}

}  // namespace gw::worldgen
