// scene.json and the other files of `groundwork perceive`.
#include "core/files.h"
#include "core/json_limits.h"
#include "core/json_geometry.h"
#include "perception/object_points.h"
#include "perception/perception.h"
#include "projection/fusion.h"
#include "sensors/pcd_writer.h"

#include "core/image_codecs.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <unordered_set>

namespace gw::perception {
namespace {

using nlohmann::json;


json pixelJson(cv::Point p) { return json::array({p.x, p.y}); }

json entropyJson(const std::array<double, 4>& h) {
  return {{"H1", roundTo(h[0], 6)}, {"H2", roundTo(h[1], 6)}, {"H3", roundTo(h[2], 6)},
          {"H4", roundTo(h[3], 6)}};
}

// Robust extent of each object's points in the base frame: 2nd to 98th percentile per axis, so a
// few stray depth pixels at the mask border do not inflate it. One pass over the label image
// gathers every object's points; each percentile is an order statistic (nth_element gives the
// value a full sort would put at that rank, in linear time).
std::map<int, json> extentsJson(const Frame& frame, const segmentation::Segmentation& seg,
                                const std::vector<markers::ObjectMarker>& objects) {
  std::map<int, std::array<std::vector<double>, 3>> axes;
  for (const auto& m : objects) axes[m.object.label];
  std::map<int, json> out;
  if (seg.labels.type() == CV_32S && seg.labels.rows == frame.height() && seg.labels.cols == frame.width()) {
    for (int v = 0; v < frame.height(); ++v) {
      const int* row = seg.labels.ptr<int>(v);
      for (int u = 0; u < frame.width(); ++u) {
        if (row[u] <= 0) continue;
        const auto it = axes.find(row[u]);
        if (it == axes.end() || !frame.hasPoint(u, v)) continue;
        const Eigen::Vector3d p = frame.pointBase(u, v);
        for (size_t a = 0; a < 3; ++a) it->second[a].push_back(p[static_cast<Eigen::Index>(a)]);
      }
    }
  }
  for (auto& [label, values] : axes) {
    if (values[0].empty()) {
      out[label] = nullptr;
      continue;
    }
    Eigen::Vector3d lo, hi;
    for (size_t a = 0; a < 3; ++a) {
      auto& x = values[a];
      const auto rank = [&](double q) { return x.begin() + static_cast<std::ptrdiff_t>(q * static_cast<double>(x.size() - 1)); };
      std::nth_element(x.begin(), rank(0.02), x.end());
      lo[static_cast<Eigen::Index>(a)] = *rank(0.02);
      std::nth_element(rank(0.02), rank(0.98), x.end());
      hi[static_cast<Eigen::Index>(a)] = *rank(0.98);
    }
    out[label] = {{"min", toJson(lo, 4)}, {"max", toJson(hi, 4)}};
  }
  return out;
}

json objectJson(const markers::ObjectMarker& m, json extent) {
  json o = {{"name", m.object.name},
            {"label", m.object.label},
            {"fragile", m.object.fragile},
            {"mask_pixels", m.maskPixels},
            {"centroid_px", json::array({roundTo(m.centroid.x, 2), roundTo(m.centroid.y, 2)})},
            {"operator_corrected", m.operatorCorrected}};
  json candidates = json::array();
  for (const auto& c : m.candidates)
    candidates.push_back({{"px", pixelJson(c.px)},
                          {"camera", toJson(c.camera, 4)},
                          {"base", toJson(c.base, 4)},
                          {"confidence", roundTo(c.confidence, 6)},
                          {"entropy", entropyJson(c.entropy)},
                          {"distance_px", roundTo(c.distancePx, 3)}});
  o["candidates"] = candidates;
  if (m.hasMarker()) {
    const markers::MarkerCandidate& best = m.marker();
    o["marker_px"] = pixelJson(best.px);
    o["marker_camera"] = toJson(best.camera, 4);
    o["marker_base"] = toJson(best.base, 4);
    o["confidence"] = roundTo(best.confidence, 6);
    o["entropy"] = entropyJson(best.entropy);
  } else {
    o["marker_px"] = nullptr;  // the mask has no valid 3D point: nothing to ground a command on
    o["marker_base"] = nullptr;
  }
  o["extent_base"] = std::move(extent);
  return o;
}

}  // namespace

// Every object's mask points in the base frame, voxel-sampled per object (the first point met
// in each voxel of `leaf`), labelled with the object's label: the surface the verifier's
// collision checks and grasp, place and hang conditions judge (plan/collision.h).
pcl::PointCloud<pcl::PointXYZL> objectPoints(const PerceptionResult& r, double leaf) {
  pcl::PointCloud<pcl::PointXYZL> out;
  const cv::Mat& labels = r.segmentation.labels;
  if (labels.empty() || labels.type() != CV_32S || labels.rows != r.frame.height() ||
      labels.cols != r.frame.width())
    return out;
  std::unordered_set<std::uint64_t> seen;
  for (int v = 0; v < labels.rows; ++v) {
    const int* row = labels.ptr<int>(v);
    for (int u = 0; u < labels.cols; ++u) {
      const int label = row[u];
      if (label <= 0 || label > 0xFFFF || !r.frame.hasPoint(u, v)) continue;
      const Eigen::Vector3d p = r.frame.pointBase(u, v);
      if (!p.allFinite()) continue;
      const Eigen::Vector3d k = (p / leaf).array().floor();
      if ((k.array().abs() > 1e6).any()) continue;
      // 16 bits of label and 16 bits per voxel coordinate (+-327 m at 1 cm) make the key.
      const auto coord = [](double c) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(c) & 0xFFFF); };
      const std::uint64_t key = (static_cast<std::uint64_t>(label) << 48) | (coord(k.x()) << 32) |
                                (coord(k.y()) << 16) | coord(k.z());
      if (!seen.insert(key).second) continue;
      pcl::PointXYZL q;
      q.x = static_cast<float>(p.x());
      q.y = static_cast<float>(p.y());
      q.z = static_cast<float>(p.z());
      q.label = static_cast<std::uint32_t>(label);
      out.push_back(q);
    }
  }
  out.width = static_cast<std::uint32_t>(out.size());
  out.height = 1;
  out.is_dense = true;
  return out;
}


json sceneJson(const PerceptionResult& r, const std::string& cloudFileName) {
  const confidence::ConfidenceParams& params = r.confidenceParams;
  json scene;
  scene["source"] = r.frame.source;
  scene["image_size"] = json::array({r.frame.width(), r.frame.height()});
  scene["intrinsics"] = {{"fx", r.frame.K.fx}, {"fy", r.frame.K.fy}, {"cx", r.frame.K.cx},
                         {"cy", r.frame.K.cy}};
  scene["camera_to_base"] = toJson(r.frame.cameraToBase);
  scene["weights"] = json::array();
  for (double l : params.weights.lambda) scene["weights"].push_back(l);
  scene["weights_preset"] = params.weights.preset;
  scene["confidence_params"] = {{"window_radius", params.windowRadius},
                                {"knn", params.knn},
                                {"min_neighbours", params.minNeighbours},
                                {"mahalanobis_max", params.mahalanobisMax},
                                {"depth_variance_max_m2", params.depthVarianceMax},
                                {"covariance_regularisation_m2", params.covarianceRegularisation},
                                {"motion_scale_m", params.motionScale},
                                {"history_frames", r.historyFrames}};
  scene["segmenter"] = r.segmenterName;
  scene["objects"] = json::array();
  std::map<int, json> extents = extentsJson(r.frame, r.segmentation, r.markers);
  for (const auto& m : r.markers) scene["objects"].push_back(objectJson(m, extents[m.object.label]));
  if (projection::isFusedFrame(r.frame)) {
    // RGB-D + LiDAR: how many points each sensor gave, and which one each marker's point came from.
    const cv::Mat sensors = projection::sensorMap(r.frame);
    int counts[4] = {0, 0, 0, 0};
    for (int v = 0; v < sensors.rows; ++v)
      for (int u = 0; u < sensors.cols; ++u) ++counts[sensors.at<std::uint8_t>(v, u) & 3];
    scene["sensors"] = {{"depth", counts[1]}, {"lidar", counts[2]}, {"lidar_densified", counts[3]}};
    for (size_t i = 0; i < r.markers.size(); ++i) {
      const markers::ObjectMarker& m = r.markers[i];
      scene["objects"][i]["marker_sensor"] =
          m.hasMarker() ? json(projection::sensorName(projection::sensorAt(r.frame, m.marker().px.x, m.marker().px.y)))
                        : json();
    }
  }
  if (r.segmentation.tablePlaneCamera) {
    // Plane n.x + d = 0 moved into the base frame: n' = R n, d' = d - n'.t
    const Eigen::Vector4d& pc = *r.segmentation.tablePlaneCamera;
    const Eigen::Vector3d n = r.frame.cameraToBase.linear() * pc.head<3>();
    const double d = pc[3] - n.dot(r.frame.cameraToBase.translation());
    scene["table_plane_base"] = json::array({roundTo(n.x(), 6), roundTo(n.y(), 6),
                                             roundTo(n.z(), 6), roundTo(d, 6)});
  }
  // Every large plane the segmenter found, in the base frame: the supports (table, floor,
  // shelves; "main" is table_plane_base's) and the walls and fronts it took as scene.
  if (!r.segmentation.planes.empty()) {
    json planes = json::array();
    for (const auto& plane : r.segmentation.planes) {
      const Eigen::Vector3d n = r.frame.cameraToBase.linear() * plane.planeCamera.head<3>();
      const double d = plane.planeCamera[3] - n.dot(r.frame.cameraToBase.translation());
      const bool main = r.segmentation.tablePlaneCamera && plane.planeCamera.isApprox(*r.segmentation.tablePlaneCamera);
      planes.push_back({{"kind", plane.support ? "support" : "other"},
                        {"plane_base", json::array({roundTo(n.x(), 6), roundTo(n.y(), 6), roundTo(n.z(), 6), roundTo(d, 6)})},
                        {"area_m2", roundTo(plane.areaM2, 3)},
                        {"objects", plane.objects},
                        {"main", main}});
    }
    scene["scene_planes"] = planes;
  }
  if (r.segmentation.workspace)
    scene["workspace_base"] = {{"min", toJson(r.segmentation.workspace->min, 4)},
                               {"max", toJson(r.segmentation.workspace->max, 4)}};
  if (!cloudFileName.empty()) scene["cloud"] = cloudFileName;
  json timing = json::object();
  for (const auto& [stage, ms] : r.timingsMs) timing[stage] = roundTo(ms, 3);
  scene["timing_ms"] = timing;
  return scene;
}

Status writePerceptionOutputs(const PerceptionResult& r, const std::string& dir) {
  if (auto st = ensureDirectory(dir); !st) return st;
  namespace fs = std::filesystem;
  const auto path = [&](const char* name) { return (fs::path(dir) / name).string(); };
  try {
    if (!gw::image::imwrite(path("annotated.png"), r.annotated))
      return makeError(path("annotated.png") + ": cannot write image");
    if (!r.heatmap.empty() && !gw::image::imwrite(path("confidence.png"), r.heatmap))
      return makeError(path("confidence.png") + ": cannot write image");
    // The objects' masks as a 16-bit label image: pixel = the object's label in scene.json.
    cv::Mat labels(r.frame.height(), r.frame.width(), CV_16U, cv::Scalar(0));
    const cv::Mat& seg = r.segmentation.labels;
    if (seg.type() == CV_32S && seg.size() == labels.size()) {
      std::vector<bool> listed(r.segmentation.objects.size() + 1, false);
      for (const auto& m : r.markers)
        if (m.object.label > 0 && static_cast<size_t>(m.object.label) < listed.size()) listed[static_cast<size_t>(m.object.label)] = true;
      for (int v = 0; v < labels.rows; ++v) {
        const int* in = seg.ptr<int>(v);
        std::uint16_t* out = labels.ptr<std::uint16_t>(v);
        for (int u = 0; u < labels.cols; ++u)
          if (in[u] > 0 && static_cast<size_t>(in[u]) < listed.size() && listed[static_cast<size_t>(in[u])])
            out[u] = static_cast<std::uint16_t>(in[u]);
      }
    }
    if (!gw::image::imwrite(path("labels.png"), labels)) return makeError(path("labels.png") + ": cannot write image");
  } catch (const cv::Exception& e) {
    return makeError(dir + ": cannot write images (" + e.what() + ")");
  }
  std::string cloudName;
  if (r.cloudBase && !r.cloudBase->empty()) {
    cloudName = "cloud_base.pcd";
    std::vector<std::uint8_t> records(r.cloudBase->size() * 12);
    for (std::size_t i = 0; i < r.cloudBase->size(); ++i)
      std::memcpy(records.data() + 12 * i, (*r.cloudBase)[i].data, 12);
    if (auto st = sensors::writePcdBinary(path("cloud_base.pcd"), {{"x"}, {"y"}, {"z"}},
                                          std::uint32_t(r.cloudBase->size()), records);
        !st)
      return Error{st.error()};
  }
  json scene = sceneJson(r, cloudName);
  const pcl::PointCloud<pcl::PointXYZL> objects = objectPoints(r, kObjectPointLeafM);
  if (!objects.empty()) {
    std::vector<std::uint8_t> records(objects.size() * 16);
    for (std::size_t i = 0; i < objects.size(); ++i) {
      std::memcpy(records.data() + 16 * i, objects[i].data, 12);
      std::memcpy(records.data() + 16 * i + 12, &objects[i].label, 4);
    }
    if (auto st = sensors::writePcdBinary(path("objects_base.pcd"), {{"x"}, {"y"}, {"z"}, {"label", 'U', 4}},
                                          std::uint32_t(objects.size()), records);
        !st)
      return Error{st.error()};
    scene["object_points"] = "objects_base.pcd";
  }
  return writeFile(path("scene.json"), dumpLenient(scene, 2) + "\n");
}

}  // namespace gw::perception
