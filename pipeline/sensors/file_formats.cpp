// The sensors stage's file formats behind FrameFormat (see the header).
#include "sensors/file_formats.h"

#include "core/files.h"
#include "sensors/image_decode.h"
#include "sensors/lidar_input.h"

#include <opencv2/imgcodecs.hpp>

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
  std::error_code ec;
  if (fs::is_regular_file(dir / "label_2.txt", ec)) in.masksPath = (dir / "label_2.txt").string();
  return in;
}

}  // namespace gw::sensors
