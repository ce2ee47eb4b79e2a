// groundwork register: project a KITTI LiDAR scan into its camera image and write the projected
// points (projected.csv) and a depth-coloured overlay (overlay.png).
#include "commands/cli.h"
#include "commands/commands.h"

#include "core/files.h"
#include "projection/overlay.h"
#include "projection/projection.h"
#include "document/input_source.h"
#include "sensors/frame_format.h"

#include "core/image_codecs.h"

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace gw::app {
namespace {

Status writePng(const std::string& path, const cv::Mat& image) {
  std::vector<uchar> bytes;
  if (!gw::image::imencode(".png", image, bytes)) return makeError(path + ": cannot encode PNG");
  return writeFile(path, std::string(bytes.begin(), bytes.end()));
}

}  // namespace

int runRegister(int argc, char** argv) {
  QCommandLineParser p;
  p.addOptions({
      {"image", "Camera image (PNG, JPEG).", "FILE"},
      {"lidar", "LiDAR scan: KITTI .bin, PCD or PLY.", "FILE"},
      {"kitti-calib", "KITTI calib.txt (P2, R0_rect, Tr_velo_to_cam).", "FILE"},
      {"out", "Output folder (created).", "DIR"},
  });
  if (auto code =
          parseOrExit(p, argumentsOf(argc, argv),
                      "Projects a LiDAR scan into a camera image with KITTI calibration and "
                      "writes DIR/projected.csv (index,u,v,depth of every point in front of "
                      "the camera and inside the image) and DIR/overlay.png (points "
                      "coloured by depth over the image)."))
    return *code;
  for (const char* required : {"image", "lidar", "kitti-calib", "out"})
    if (!p.isSet(required)) return usage(std::string("--") + required + " is required");
  const std::string imagePath = opt(p, "image");
  const std::string lidarPath = opt(p, "lidar");
  const std::string outDir = opt(p, "out");

  // The image, the scan and the calibration open as the registry's kitti format, as perceive's
  // --image --lidar --kitti-calib do; the frame holds the image (K sized to it) and the whole scan in
  // the camera frame, index for index, and fails when no point lands in the image.
  const sensors::FrameFormat* kitti = document::inputFormats().named("kitti");
  if (!kitti) return fail("no input format 'kitti' in this build");
  auto opened = kitti->open({imagePath, lidarPath, opt(p, "kitti-calib")}, {});
  if (!opened) return fail(opened.error());
  auto frame = opened->source->frame(0);
  if (!frame) return fail(frame.error());
  const Intrinsics& K = frame->K;
  const auto points = projection::projectPoints(frame->lidarCamera, Eigen::Affine3d::Identity(), K);
  if (points.empty())
    return fail(lidarPath + ": no LiDAR point lands in " + imagePath + " (wrong calibration?)");
  if (auto st = ensureDirectory(outDir); !st) return fail(st.error());
  const std::string csvPath = (std::filesystem::path(outDir) / "projected.csv").string();
  const std::string pngPath = (std::filesystem::path(outDir) / "overlay.png").string();
  if (auto st = writeFile(csvPath, projection::projectedPointsCsv(points)); !st) return fail(st.error());
  if (auto st = writePng(pngPath, projection::drawDepthOverlay(frame->bgr, points)); !st) return fail(st.error());
  std::printf("%zu of %zu LiDAR points project into the %dx%d image\n", points.size(),
              frame->lidarCamera.size(), K.width, K.height);
  std::printf("wrote %s\nwrote %s\n", csvPath.c_str(), pngPath.c_str());
  return 0;
}

}  // namespace gw::app
