#include "document/input_source.h"

#include "core/files.h"
#include "sensors/lidar_input.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace gw::document {
namespace {

namespace fs = std::filesystem;

std::string lowerExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

bool isImage(const std::string& path) {
  const std::string ext = lowerExtension(path);
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg";
}

// The KITTI frame folder a path names or lies in: image_2.png, velodyne.bin and calib.txt
// side by side.
std::optional<fs::path> kittiFolder(const std::string& path) {
  std::error_code ec;
  fs::path dir = fs::is_directory(path, ec) ? fs::path(path) : fs::path(path).parent_path();
  for (const char* f : {"image_2.png", "velodyne.bin", "calib.txt"})
    if (!fs::is_regular_file(dir / f, ec)) return std::nullopt;
  return dir;
}

// The depth image of a pair is the 16-bit (or float) one.
Result<bool> isDepthImage(const std::string& path) {
  if (auto st = checkReadableFile(path, 1ull << 30); !st) return Error{st.error()};
  try {
    const cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
    if (m.empty()) return makeError(path + ": not an image OpenCV can read");
    return m.channels() == 1 && (m.depth() == CV_16U || m.depth() == CV_32F);
  } catch (const cv::Exception& e) {
    return makeError(path + ": cannot read image (" + e.what() + ")");
  }
}

Result<OpenedInput> openScene(const std::string& path) {
  auto scene = loadSceneDescription(path);
  if (!scene) return Error{scene.error()};
  OpenedInput in;
  in.kind = InputKind::Scene;
  in.source = std::shared_ptr<FrameSource>(makeFrameSource(*scene));
  in.masksPath = scene->masksPath;
  for (const auto& o : scene->objects) in.naming.known.push_back({o.label, o.name, o.fragile});
  in.task = scene->task;
  in.scene = std::move(scene).value();
  return in;
}

Result<OpenedInput> openKitti(const fs::path& dir) {
  auto calib = loadKittiCalib((dir / "calib.txt").string());
  if (!calib) return Error{calib.error()};
  OpenedInput in;
  in.kind = InputKind::Kitti;
  in.source = std::make_shared<LidarCameraSource>((dir / "image_2.png").string(),
                                                  (dir / "velodyne.bin").string(), *calib);
  std::error_code ec;
  if (fs::is_regular_file(dir / "label_2.txt", ec)) in.masksPath = (dir / "label_2.txt").string();
  return in;
}

Result<OpenedInput> openRgbd(const std::vector<std::string>& paths, const RgbdDefaults& d) {
  auto firstIsDepth = isDepthImage(paths[0]);
  if (!firstIsDepth) return Error{firstIsDepth.error()};
  auto secondIsDepth = isDepthImage(paths[1]);
  if (!secondIsDepth) return Error{secondIsDepth.error()};
  if (*firstIsDepth == *secondIsDepth)
    return makeError(paths[0] + " and " + paths[1] +
                     ": an RGB-D pair needs one colour image and one 16-bit depth image");
  if (!(d.depthScale > 0)) return makeError("the depth scale must be positive");
  OpenedInput in;
  in.kind = InputKind::Rgbd;
  const std::string& rgb = *firstIsDepth ? paths[1] : paths[0];
  const std::string& depth = *firstIsDepth ? paths[0] : paths[1];
  in.source = std::make_shared<RgbdSource>(std::vector<RgbdPaths>{{rgb, depth}}, d.depthScale, d.K);
  return in;
}

}  // namespace

const char* inputKindName(InputKind kind) {
  switch (kind) {
    case InputKind::Scene: return "scene";
    case InputKind::Pcd: return "pcd";
    case InputKind::Rgbd: return "rgbd";
    case InputKind::Kitti: return "kitti";
    case InputKind::Live: return "live";
  }
  return "pcd";
}

Result<InputKind> classifyInput(const std::vector<std::string>& paths) {
  if (paths.empty()) return makeError("nothing to open");
  if (paths.size() == 2 && isImage(paths[0]) && isImage(paths[1])) return InputKind::Rgbd;
  if (paths.size() != 1)
    return makeError("open one scene file, PCD or KITTI folder, or two images (colour + depth)");
  const std::string& p = paths[0];
  if (kittiFolder(p)) return InputKind::Kitti;
  const std::string ext = lowerExtension(p);
  if (ext == ".json") return InputKind::Scene;
  if (ext == ".pcd") return InputKind::Pcd;
  if (isImage(p)) return makeError(p + ": an image alone has no depth; drop its depth image with it");
  return makeError(p + ": not a scene (.json), an organized PCD (.pcd), a KITTI frame folder or an RGB-D pair");
}

Result<OpenedInput> openInput(const std::vector<std::string>& paths, const RgbdDefaults& rgbd) {
  auto kind = classifyInput(paths);
  if (!kind) return Error{kind.error()};
  Result<OpenedInput> opened = makeError("unreachable");
  switch (*kind) {
    case InputKind::Scene: opened = openScene(paths[0]); break;
    case InputKind::Kitti: opened = openKitti(*kittiFolder(paths[0])); break;
    case InputKind::Rgbd: opened = openRgbd(paths, rgbd); break;
    case InputKind::Pcd: {
      if (auto st = checkReadableFile(paths[0], 1ull << 32); !st) return Error{st.error()};
      OpenedInput in;
      in.kind = InputKind::Pcd;
      in.source = std::make_shared<PcdSource>(paths[0]);
      opened = std::move(in);
      break;
    }
    case InputKind::Live: return makeError("a live stream is opened with openLive, not from paths");
  }
  if (opened) opened->paths = paths;
  return opened;
}

std::unique_ptr<Segmenter> makeSegmenter(const OpenedInput& input) {
  const std::string& masks = input.masksPath;
  if (lowerExtension(masks) == ".txt") return std::make_unique<KittiLabelSegmenter>(masks);
  if (!masks.empty()) return std::make_unique<MaskFileSegmenter>(masks, input.naming);
  return std::make_unique<TabletopSegmenter>(TabletopParams{}, input.naming);
}

Result<Segmentation> ShowAnywaySegmenter::segment(const Frame& frame) {
  auto result = inner_->segment(frame);
  if (result) return result;
  failure_ = result.error();
  Segmentation none;
  none.labels = cv::Mat::zeros(frame.height(), frame.width(), CV_32S);
  return none;
}

Result<std::shared_ptr<SceneState>> perceiveFrame(const OpenedInput& input, int index,
                                                  const PerceptionOptions& options) {
  std::vector<Frame> history;
  for (int i = std::max(0, index - kHistoryFrames); i < index; ++i) {
    auto f = input.source->frame(i);
    if (!f) return Error{f.error()};
    history.push_back(std::move(f).value());
  }
  auto frame = input.source->frame(index);
  if (!frame) return Error{frame.error()};
  std::vector<const Frame*> previous;
  for (const auto& f : history) previous.push_back(&f);
  ShowAnywaySegmenter segmenter(makeSegmenter(input));
  auto result = runPerception(std::move(frame).value(), previous, segmenter, options);
  if (!result) return Error{result.error()};
  auto state = SceneState::create(std::move(result).value());
  if (state) state.value()->setSegmentationNote(segmenter.failure());
  return state;
}

}  // namespace gw::document
