#include "sensors/scene_description.h"

#include "sensors/camera_to_base_file.h"
#include "sensors/fused_input.h"
#include "core/json_limits.h"
#include "core/numbers.h"

#include "core/files.h"
#include "core/json_geometry.h"
#include "sensors/intrinsics_io.h"
#include "sensors/trajectory.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

namespace gw::sensors {
namespace {

using nlohmann::json;

constexpr std::uint64_t kMaxSceneBytes = 16ull << 20;
constexpr size_t kMaxSequenceFrames = 100000;
constexpr double kDefaultRateHz = 30;

// Shared by every parser below: the scene file, for messages and for resolving paths.
struct SceneContext {
  std::string path;

  Error fail(const std::string& where, const std::string& problem) const {
    return makeError(path + ": " + (where.empty() ? "" : "'" + where + "': ") + problem);
  }

  Status checkKeys(const json& obj, const std::set<std::string>& allowed,
                   const std::string& where) const {
    if (!obj.is_object()) return fail(where, "expected a JSON object");
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      if (allowed.count(it.key())) continue;
      std::string list;
      for (const auto& k : allowed) list += (list.empty() ? "" : ", ") + k;
      return fail(where, "unknown key '" + it.key() + "' (allowed: " + list + ")");
    }
    return {};
  }

  Result<std::string> string(const json& obj, const std::string& key,
                             const std::string& where) const {
    const auto it = obj.find(key);
    const std::string at = where.empty() ? key : where + "." + key;
    if (it == obj.end()) return fail("", "missing key '" + at + "'");
    if (!it->is_string() || it->get<std::string>().empty())
      return fail(at, "expected a non-empty string");
    return it->get<std::string>();
  }

  // A file named by the scene, resolved against the scene's folder; it must exist.
  Result<std::string> file(const json& obj, const std::string& key,
                           const std::string& where) const {
    auto name = string(obj, key, where);
    if (!name) return name;
    const std::string resolved = resolveRelativeTo(path, *name);
    if (auto st = checkReadableFile(resolved, 1ull << 32); !st)
      return fail(where.empty() ? key : where + "." + key, st.error());
    return resolved;
  }

  Result<double> positive(const json& obj, const std::string& key, const std::string& where) const {
    const auto it = obj.find(key);
    const std::string at = where + "." + key;
    if (it == obj.end()) return fail("", "missing key '" + at + "'");
    if (!it->is_number() || !(it->get<double>() > 0) || !std::isfinite(it->get<double>()))
      return fail(at, "expected a positive number");
    return it->get<double>();
  }

  // [fx, fy, cx, cy] inline, or the name of an Open3D intrinsics JSON file.
  Result<Intrinsics> intrinsics(const json& obj, const std::string& where) const {
    const auto it = obj.find("intrinsics");
    const std::string at = where + ".intrinsics";
    if (it == obj.end()) return fail("", "missing key '" + at + "'");
    if (it->is_string()) {
      auto f = file(obj, "intrinsics", where);
      if (!f) return Error{f.error()};
      auto K = loadIntrinsicsFile(*f);
      if (!K) return fail(at, K.error());
      return K;
    }
    if (!it->is_array() || it->size() != 4)
      return fail(at, "expected [fx, fy, cx, cy] or the name of an intrinsics JSON file");
    std::string text;
    for (const auto& x : *it) {
      if (!x.is_number()) return fail(at, "expected numbers [fx, fy, cx, cy]");
      text += (text.empty() ? "" : ",") + formatShortest(x.get<double>());  // exact round trip
    }
    auto K = parseIntrinsics(text);
    if (!K) return fail(at, K.error());
    return K;
  }

  Result<std::vector<std::string>> files(const json& obj, const std::string& key,
                                         const std::string& where) const {
    const auto it = obj.find(key);
    const std::string at = where + "." + key;
    if (it == obj.end()) return fail("", "missing key '" + at + "'");
    if (!it->is_array() || it->empty() || it->size() > kMaxSequenceFrames)
      return fail(at, "expected a non-empty array of file names");
    std::vector<std::string> out;
    for (size_t i = 0; i < it->size(); ++i) {
      json one = {{"f", (*it)[i]}};
      auto f = file(one, "f", at + "[" + std::to_string(i) + "]");
      if (!f) return Error{f.error()};
      out.push_back(*f);
    }
    return out;
  }
};

// The scan fused into an RGB-D pair: "lidar" with "lidar_to_camera" (a matrix inline, or the name
// of a JSON file holding one) or "kitti_calib" (its transform; the pair's intrinsics project).
Status parseFusedLidar(const SceneContext& ctx, const json& in, SceneDescription& scene) {
  auto lidar = ctx.file(in, "lidar", "input");
  if (!lidar) return Error{lidar.error()};
  if (in.contains("kitti_calib") == in.contains("lidar_to_camera"))
    return ctx.fail("input", "with 'lidar', give exactly one of 'lidar_to_camera' and 'kitti_calib'");
  LidarCalibration calib;
  if (in.contains("kitti_calib")) {
    auto file = ctx.file(in, "kitti_calib", "input");
    if (!file) return Error{file.error()};
    auto kitti = loadKittiCalib(*file);
    if (!kitti) return ctx.fail("input.kitti_calib", kitti.error());
    calib.lidarToCamera = kitti->lidarToCamera;
    calib.source = *file;
  } else if (in["lidar_to_camera"].is_string()) {
    auto file = ctx.file(in, "lidar_to_camera", "input");
    if (!file) return Error{file.error()};
    auto T = loadLidarToCameraFile(*file);
    if (!T) return ctx.fail("input.lidar_to_camera", T.error());
    calib.lidarToCamera = *T;
    calib.source = *file;
  } else {
    auto T = transformFromJson(in["lidar_to_camera"], "input.lidar_to_camera");
    if (!T) return ctx.fail("", T.error());
    calib.lidarToCamera = Eigen::Affine3d(T->matrix());
    calib.source = ctx.path;
  }
  calib.K = scene.intrinsics;
  scene.kind = SceneInputKind::RgbdLidar;
  scene.lidarPath = *lidar;
  scene.lidarCalibration = calib;
  return {};
}

Status parseRgbdInput(const SceneContext& ctx, const json& in, SceneDescription& scene) {
  const bool fused = in.contains("lidar");
  const std::set<std::string> keys =
      fused ? std::set<std::string>{"rgb", "depth", "depth_scale", "intrinsics", "lidar", "lidar_to_camera", "kitti_calib"}
            : std::set<std::string>{"rgb", "depth", "depth_scale", "intrinsics"};
  if (auto st = ctx.checkKeys(in, keys, "input"); !st) return st;
  auto rgb = ctx.file(in, "rgb", "input");
  if (!rgb) return Error{rgb.error()};
  auto depth = ctx.file(in, "depth", "input");
  if (!depth) return Error{depth.error()};
  auto scale = ctx.positive(in, "depth_scale", "input");
  if (!scale) return Error{scale.error()};
  auto K = ctx.intrinsics(in, "input");
  if (!K) return Error{K.error()};
  scene.kind = SceneInputKind::Rgbd;
  scene.rgbdFrames = {{*rgb, *depth}};
  scene.depthScale = *scale;
  scene.intrinsics = *K;
  if (fused) return parseFusedLidar(ctx, in, scene);
  return {};
}

Status parseLidarInput(const SceneContext& ctx, const json& in, SceneDescription& scene) {
  const bool kitti = in.contains("kitti_calib");
  const std::set<std::string> keys =
      kitti ? std::set<std::string>{"image", "lidar", "kitti_calib"}
            : std::set<std::string>{"image", "lidar", "intrinsics", "lidar_to_camera"};
  if (auto st = ctx.checkKeys(in, keys, "input"); !st) return st;
  auto image = ctx.file(in, "image", "input");
  if (!image) return Error{image.error()};
  auto lidar = ctx.file(in, "lidar", "input");
  if (!lidar) return Error{lidar.error()};
  Result<LidarCalibration> calib = makeError("");
  if (kitti) {
    auto calibFile = ctx.file(in, "kitti_calib", "input");
    if (!calibFile) return Error{calibFile.error()};
    calib = loadKittiCalib(*calibFile);
    if (!calib) return ctx.fail("input.kitti_calib", calib.error());
  } else {
    auto K = ctx.intrinsics(in, "input");
    if (!K) return Error{K.error()};
    if (!in.contains("lidar_to_camera"))
      return ctx.fail("", "missing key 'input.lidar_to_camera' (or give 'input.kitti_calib')");
    auto T = transformFromJson(in["lidar_to_camera"], "input.lidar_to_camera");
    if (!T) return ctx.fail("", T.error());
    calib = makeLidarCalibration(*K, Eigen::Affine3d(T->matrix()), ctx.path);
    if (!calib) return Error{calib.error()};
  }
  scene.kind = SceneInputKind::LidarCamera;
  scene.imagePath = *image;
  scene.lidarPath = *lidar;
  scene.lidarCalibration = *calib;
  return {};
}

Status parseInput(const SceneContext& ctx, const json& in, SceneDescription& scene) {
  if (!in.is_object()) return ctx.fail("input", "expected a JSON object");
  if (in.contains("pcd")) {
    if (auto st = ctx.checkKeys(in, {"pcd"}, "input"); !st) return st;
    auto pcd = ctx.file(in, "pcd", "input");
    if (!pcd) return Error{pcd.error()};
    scene.kind = SceneInputKind::Pcd;
    scene.pcdPath = *pcd;
    return {};
  }
  if (in.contains("rgb") || in.contains("depth")) return parseRgbdInput(ctx, in, scene);
  if (in.contains("image") || in.contains("lidar")) return parseLidarInput(ctx, in, scene);
  return ctx.fail("input", "names no input: expected 'pcd', 'rgb' + 'depth' (optionally + 'lidar'), or "
                           "'image' + 'lidar'");
}

Status parseSequence(const SceneContext& ctx, const json& seq, SceneDescription& scene) {
  const std::set<std::string> keys{"rgb",        "depth",      "depth_scale",
                                   "intrinsics", "trajectory", "rate_hz"};
  if (auto st = ctx.checkKeys(seq, keys, "sequence"); !st) return st;
  auto rgb = ctx.files(seq, "rgb", "sequence");
  if (!rgb) return Error{rgb.error()};
  auto depth = ctx.files(seq, "depth", "sequence");
  if (!depth) return Error{depth.error()};
  if (rgb->size() != depth->size())
    return ctx.fail("sequence", "'rgb' has " + std::to_string(rgb->size()) +
                                    " files but 'depth' has " + std::to_string(depth->size()));
  auto scale = ctx.positive(seq, "depth_scale", "sequence");
  if (!scale) return Error{scale.error()};
  auto K = ctx.intrinsics(seq, "sequence");
  if (!K) return Error{K.error()};
  scene.rateHz = kDefaultRateHz;
  if (seq.contains("rate_hz")) {
    auto rate = ctx.positive(seq, "rate_hz", "sequence");
    if (!rate) return Error{rate.error()};
    scene.rateHz = *rate;
  }
  if (seq.contains("trajectory")) {
    auto file = ctx.file(seq, "trajectory", "sequence");
    if (!file) return Error{file.error()};
    auto poses = loadTrajectory(*file, *rgb);
    if (!poses) return ctx.fail("sequence.trajectory", poses.error());
    if (poses->size() < rgb->size())
      return ctx.fail("sequence.trajectory", *file + ": has " + std::to_string(poses->size()) +
                                                 " poses for " + std::to_string(rgb->size()) +
                                                 " frames");
    scene.trajectory = std::move(*poses);
  }
  scene.kind = SceneInputKind::Rgbd;
  scene.isSequence = true;
  for (size_t i = 0; i < rgb->size(); ++i) scene.rgbdFrames.push_back({(*rgb)[i], (*depth)[i]});
  scene.depthScale = *scale;
  scene.intrinsics = *K;
  return {};
}

Status parseObjects(const SceneContext& ctx, const json& list, SceneDescription& scene) {
  if (!list.is_array()) return ctx.fail("objects", "expected an array of objects");
  std::set<int> seen;
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string where = "objects[" + std::to_string(i) + "]";
    const json& o = list[i];
    if (auto st = ctx.checkKeys(o, {"label", "name", "fragile"}, where); !st) return st;
    if (!o.contains("label") || !o["label"].is_number_integer() ||
        o["label"].get<long long>() < 1 || o["label"].get<long long>() > 65535)
      return ctx.fail(where + ".label", "expected an integer mask label in 1..65535");
    SceneObject obj;
    obj.label = static_cast<int>(o["label"].get<long long>());
    if (!seen.insert(obj.label).second)
      return ctx.fail(where + ".label", "label " + std::to_string(obj.label) + " appears twice");
    auto name = ctx.string(o, "name", where);
    if (!name) return Error{name.error()};
    obj.name = *name;
    if (o.contains("fragile")) {
      if (!o["fragile"].is_boolean()) return ctx.fail(where + ".fragile", "expected true or false");
      obj.fragile = o["fragile"].get<bool>();
    }
    scene.objects.push_back(obj);
  }
  return {};
}

// Frame i of a trajectory sits at camera_to_base * pose_0^-1 * pose_i: frame 0 is where the
// scene file says the camera is, later frames move with the recorded camera motion.
void placeFrames(SceneDescription& scene) {
  const size_t n = scene.kind == SceneInputKind::Rgbd ? scene.rgbdFrames.size() : 1;
  scene.frameCameraToBase.assign(n, scene.cameraToBase);
  if (scene.trajectory.empty()) return;
  const Eigen::Isometry3d firstInverse = scene.trajectory.front().inverse();
  for (size_t i = 0; i < n; ++i)
    scene.frameCameraToBase[i] = scene.cameraToBase * firstInverse * scene.trajectory[i];
}

Status parseScene(const SceneContext& ctx, const json& j, SceneDescription& scene) {
  const std::set<std::string> keys{"name",  "camera_to_base", "camera_to_base_file", "input", "sequence",
                                   "masks", "objects",        "task"};
  if (auto st = ctx.checkKeys(j, keys, ""); !st) return st;
  scene.name = std::filesystem::path(ctx.path).stem().string();
  if (j.contains("name")) {
    auto name = ctx.string(j, "name", "");
    if (!name) return Error{name.error()};
    scene.name = *name;
  }
  if (j.contains("camera_to_base")) {
    auto T = transformFromJson(j["camera_to_base"], "camera_to_base");
    if (!T) return ctx.fail("", T.error());
    scene.cameraToBase = *T;
  }
  if (j.contains("camera_to_base_file")) {
    if (j.contains("camera_to_base"))
      return ctx.fail("camera_to_base_file", "give camera_to_base or camera_to_base_file, not both");
    auto file = ctx.file(j, "camera_to_base_file", "");
    if (!file) return Error{file.error()};
    auto calibrated = loadCameraToBaseFile(*file);
    if (!calibrated) return ctx.fail("camera_to_base_file", calibrated.error());
    scene.cameraToBase = calibrated->cameraToBase;
    scene.cameraToBaseGuess = calibrated->guess;
  }
  if (j.contains("input") == j.contains("sequence"))
    return ctx.fail("", "give exactly one of 'input' and 'sequence'");
  if (auto st = j.contains("input") ? parseInput(ctx, j["input"], scene)
                                    : parseSequence(ctx, j["sequence"], scene);
      !st)
    return st;
  if (j.contains("masks")) {
    auto masks = ctx.file(j, "masks", "");
    if (!masks) return Error{masks.error()};
    scene.masksPath = *masks;
  }
  if (j.contains("objects"))
    if (auto st = parseObjects(ctx, j["objects"], scene); !st) return st;
  if (j.contains("task")) {
    if (!j["task"].is_string()) return ctx.fail("task", "expected a string");
    scene.task = j["task"].get<std::string>();
  }
  placeFrames(scene);
  return {};
}

}  // namespace

const SceneObject* SceneDescription::object(int label) const {
  for (const auto& o : objects)
    if (o.label == label) return &o;
  return nullptr;
}

Result<SceneDescription> loadSceneDescription(const std::string& path) {
  auto text = readFile(path, kMaxSceneBytes);
  if (!text) return Error{text.error()};
  auto parsed = parseJsonBounded(*text, path);
  if (!parsed) return Error{parsed.error()};
  const json j = std::move(parsed).value();
  SceneContext ctx{path};
  SceneDescription scene;
  scene.path = path;
  try {
    if (auto st = parseScene(ctx, j, scene); !st) return Error{st.error()};
  } catch (const json::exception& e) {  // a type the checks above did not foresee
    return makeError(path + ": unexpected value (" + e.what() + ")");
  }
  return scene;
}

std::unique_ptr<FrameSource> makeFrameSource(const SceneDescription& scene) {
  switch (scene.kind) {
    case SceneInputKind::Pcd:
      return std::make_unique<PcdSource>(scene.pcdPath, scene.cameraToBase);
    case SceneInputKind::Rgbd:
      return std::make_unique<RgbdSource>(scene.rgbdFrames, scene.depthScale, scene.intrinsics,
                                          scene.frameCameraToBase, scene.rateHz);
    case SceneInputKind::LidarCamera:
      return std::make_unique<LidarCameraSource>(scene.imagePath, scene.lidarPath,
                                                 scene.lidarCalibration, scene.cameraToBase);
    case SceneInputKind::RgbdLidar:
      return std::make_unique<RgbdLidarSource>(
          RgbdLidarPaths{scene.rgbdFrames.front().rgb, scene.rgbdFrames.front().depth, scene.lidarPath, scene.depthScale,
                         scene.intrinsics, scene.lidarCalibration.lidarToCamera, scene.lidarCalibration.source},
          scene.cameraToBase);
  }
  return nullptr;
}

}  // namespace gw::sensors
