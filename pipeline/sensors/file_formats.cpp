// The sensors stage's file formats behind FrameFormat (see the header).
#include "sensors/file_formats.h"

#include "core/files.h"
#include "sensors/fused_input.h"
#include "sensors/image_decode.h"
#include "sensors/lidar_input.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <filesystem>

namespace gw::sensors {
namespace {

namespace fs = std::filesystem;

bool isImage(const std::string& path) {
  const std::string ext = lowerExtension(path);
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg";
}

// A LiDAR scan loadLidarScan reads: KITTI .bin, PCD or PLY.
bool isScan(const std::string& path) {
  const std::string ext = lowerExtension(path);
  return ext == ".bin" || ext == ".pcd" || ext == ".ply";
}

bool isOne(const std::vector<std::string>& paths, const char* extension) {
  return paths.size() == 1 && lowerExtension(paths[0]) == extension;
}

std::optional<fs::path> kittiFolder(const std::string& path) {
  std::error_code ec;
  fs::path dir = fs::is_directory(path, ec) ? fs::path(path) : fs::path(path).parent_path();
  for (const char* f : {"image_2.png", "velodyne.bin", "calib.txt"})
    if (!fs::is_regular_file(dir / f, ec)) return std::nullopt;
  return dir;
}

// The depth image of a pair is the 16-bit (or float) one.
Result<bool> isDepthImage(const std::string& path) {
  auto m = decodeImageFile(path, cv::IMREAD_UNCHANGED);
  if (!m) return Error{m.error()};
  return m->channels() == 1 && (m->depth() == CV_16U || m->depth() == CV_32F);
}

// A LiDAR-to-camera extrinsic as RgbdLidarFormat takes it: a JSON matrix (.json), else a KITTI
// calibration (a file or the raw calibration's folder), of which only the transform is used.
Result<LidarCalibration> loadExtrinsic(const std::string& path, const Intrinsics& K) {
  if (lowerExtension(path) == ".json") {
    auto T = loadLidarToCameraFile(path);
    if (!T) return Error{T.error()};
    return LidarCalibration{K, *T, path};
  }
  auto kitti = loadKittiCalib(path);
  if (!kitti) return Error{kitti.error()};
  return LidarCalibration{K, kitti->lidarToCamera, path};
}

// The four paths of an RGB-D pair with a scan, by kind; false when they are not two images, one
// scan and one calibration.
struct FusedPaths {
  std::vector<std::string> images;
  std::string scan, calibration;
};

std::optional<FusedPaths> sortFusedPaths(const std::vector<std::string>& paths) {
  if (paths.size() != 4) return std::nullopt;
  FusedPaths out;
  for (const auto& p : paths) {
    if (isImage(p)) out.images.push_back(p);
    else if (isScan(p) && out.scan.empty()) out.scan = p;
    else if (out.calibration.empty()) out.calibration = p;
    else return std::nullopt;
  }
  if (out.images.size() != 2 || out.scan.empty() || out.calibration.empty()) return std::nullopt;
  return out;
}

}  // namespace

bool SceneFileFormat::supports(const std::vector<std::string>& paths) const {
  return isOne(paths, ".json");
}

Result<OpenedFrames> SceneFileFormat::open(const std::vector<std::string>& paths,
                                           const FormatOptions&) const {
  auto scene = loadSceneDescription(paths[0]);
  if (!scene) return Error{scene.error()};
  OpenedFrames in;
  in.source = std::shared_ptr<FrameSource>(makeFrameSource(*scene));
  if (scene->kind == SceneInputKind::LidarCamera || scene->kind == SceneInputKind::RgbdLidar)
    in.lidar = LidarInput{scene->lidarPath, scene->lidarCalibration};
  in.masksPath = scene->masksPath;
  in.objects = scene->objects;
  in.task = scene->task;
  in.scene = std::move(scene).value();
  return in;
}

bool PcdFormat::supports(const std::vector<std::string>& paths) const {
  return isOne(paths, ".pcd");
}

Result<OpenedFrames> PcdFormat::open(const std::vector<std::string>& paths,
                                     const FormatOptions&) const {
  if (auto st = checkReadableFile(paths[0], 1ull << 32); !st) return Error{st.error()};
  OpenedFrames in;
  in.source = std::make_shared<PcdSource>(paths[0]);
  return in;
}

bool RgbdPairFormat::supports(const std::vector<std::string>& paths) const {
  return paths.size() == 2 && isImage(paths[0]) && isImage(paths[1]);
}

std::string RgbdPairFormat::refusal(const std::vector<std::string>& paths) const {
  if (paths.size() == 1 && isImage(paths[0]))
    return paths[0] + ": an image alone has no depth; drop its depth image with it";
  return {};
}

Result<OpenedFrames> RgbdPairFormat::open(const std::vector<std::string>& paths,
                                          const FormatOptions& d) const {
  auto firstIsDepth = isDepthImage(paths[0]);
  if (!firstIsDepth) return Error{firstIsDepth.error()};
  auto secondIsDepth = isDepthImage(paths[1]);
  if (!secondIsDepth) return Error{secondIsDepth.error()};
  if (*firstIsDepth == *secondIsDepth)
    return makeError(paths[0] + " and " + paths[1] +
                     ": an RGB-D pair needs one colour image and one 16-bit depth image");
  if (!(d.depthScale > 0)) return makeError("the depth scale must be positive");
  OpenedFrames in;
  const std::string& rgb = *firstIsDepth ? paths[1] : paths[0];
  const std::string& depth = *firstIsDepth ? paths[0] : paths[1];
  in.source = std::make_shared<RgbdSource>(std::vector<RgbdPaths>{{rgb, depth}}, d.depthScale, d.K);
  return in;
}

bool RgbdLidarFormat::supports(const std::vector<std::string>& paths) const {
  const auto sorted = sortFusedPaths(paths);
  if (!sorted) return false;
  const std::string ext = lowerExtension(sorted->calibration);
  return ext == ".json" || ext == ".txt";
}

std::string RgbdLidarFormat::refusal(const std::vector<std::string>& paths) const {
  if (paths.size() == 3 && std::count_if(paths.begin(), paths.end(), isImage) == 2 &&
      std::count_if(paths.begin(), paths.end(), isScan) == 1)
    return "an RGB-D pair with a LiDAR scan needs the scan's extrinsic too: a LiDAR-to-camera matrix (.json) "
           "or a KITTI calib.txt";
  return {};
}

Result<OpenedFrames> RgbdLidarFormat::open(const std::vector<std::string>& paths, const FormatOptions& d) const {
  const auto sorted = sortFusedPaths(paths);
  if (!sorted)
    return makeError("an RGB-D pair with a LiDAR scan is four files: the colour image, the depth image (.png, "
                     ".jpg), the scan (.bin, .pcd, .ply) and its extrinsic (.json or a KITTI calib.txt); got " +
                     std::to_string(paths.size()) + (paths.empty() ? "" : ", starting with " + paths[0]));
  if (!(d.depthScale > 0)) return makeError("the depth scale must be positive");
  auto calibration = loadExtrinsic(sorted->calibration, d.K);
  if (!calibration) return Error{calibration.error()};
  if (!calibration->lidarToCamera.matrix().allFinite())
    return makeError(sorted->calibration + ": the LiDAR-to-camera matrix holds a non-finite value");
  if (auto st = checkReadableFile(sorted->scan, 1ull << 32); !st) return Error{st.error()};
  const std::vector<std::string>& images = sorted->images;
  auto firstIsDepth = isDepthImage(images[0]);
  if (!firstIsDepth) return Error{firstIsDepth.error()};
  auto secondIsDepth = isDepthImage(images[1]);
  if (!secondIsDepth) return Error{secondIsDepth.error()};
  if (*firstIsDepth == *secondIsDepth)
    return makeError(images[0] + " and " + images[1] +
                     ": an RGB-D pair needs one colour image and one 16-bit depth image");
  RgbdLidarPaths fused{*firstIsDepth ? images[1] : images[0], *firstIsDepth ? images[0] : images[1], sorted->scan,
                       d.depthScale, d.K, calibration->lidarToCamera, sorted->calibration};
  OpenedFrames in;
  in.source = std::make_shared<RgbdLidarSource>(fused);
  in.lidar = LidarInput{sorted->scan, *calibration};
  return in;
}

bool KittiFrameFormat::supports(const std::vector<std::string>& paths) const {
  if (paths.size() == 3) return isImage(paths[0]) && isScan(paths[1]) && lowerExtension(paths[2]) == ".txt";
  return paths.size() == 1 && kittiFolder(paths[0]).has_value();
}

Result<OpenedFrames> KittiFrameFormat::open(const std::vector<std::string>& paths,
                                            const FormatOptions&) const {
  if (paths.size() == 3) {  // the image, the scan and calib.txt, named one by one
    auto calib = loadKittiCalib(paths[2]);
    if (!calib) return Error{calib.error()};
    OpenedFrames in;
    in.source = std::make_shared<LidarCameraSource>(paths[0], paths[1], *calib);
    in.lidar = LidarInput{paths[1], *calib};
    return in;
  }
  const auto folder = paths.size() == 1 ? kittiFolder(paths[0]) : std::nullopt;
  if (!folder)
    return makeError((paths.empty() ? std::string("no path") : paths[0]) +
                     ": not a KITTI frame folder (image_2.png, velodyne.bin and calib.txt)");
  const fs::path dir = *folder;
  auto calib = loadKittiCalib((dir / "calib.txt").string());
  if (!calib) return Error{calib.error()};
  OpenedFrames in;
  in.source = std::make_shared<LidarCameraSource>((dir / "image_2.png").string(),
                                                  (dir / "velodyne.bin").string(), *calib);
  in.lidar = LidarInput{(dir / "velodyne.bin").string(), *calib};
  std::error_code ec;
  if (fs::is_regular_file(dir / "label_2.txt", ec)) in.masksPath = (dir / "label_2.txt").string();
  return in;
}

}  // namespace gw::sensors
