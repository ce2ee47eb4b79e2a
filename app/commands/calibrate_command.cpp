// `groundwork calibrate`: the camera-to-base transform from a ChArUco board at a known pose
// (--image), from arm poses paired with board views (--hand-eye), or a table-frame guess
// (--table-frame). Parses options and prints; the work is in pipeline/calibration.
#include "commands/cli.h"
#include "commands/commands.h"

#include "calibration/board_pose.h"
#include "calibration/calibration_json.h"
#include "calibration/hand_eye.h"
#include "calibration/table_frame.h"
#include "core/files.h"
#include "core/json_geometry.h"
#include "core/json_limits.h"
#include "core/numbers.h"
#include "document/input_source.h"
#include "sensors/image_decode.h"
#include "sensors/intrinsics_io.h"

#include "core/image_codecs.h"

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>

namespace gw::app {
namespace {

struct Observed {
  calibration::BoardObservation observation;
  cv::Mat image;
};

Result<Observed> observeFile(const std::string& path, Intrinsics K, const calibration::BoardSpec& spec) {
  auto image = sensors::decodeImageFile(path, cv::IMREAD_COLOR);
  if (!image) return Error{image.error()};
  if (auto st = sensors::fitIntrinsicsToImage(K, image->cols, image->rows, path); !st) return Error{st.error()};
  auto obs = calibration::observeBoard(*image, K, spec, path);
  if (!obs) return Error{obs.error()};
  return Observed{std::move(obs).value(), std::move(image).value()};
}

Status writeJson(const std::string& path, const nlohmann::json& j) {
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty())
    if (auto st = ensureDirectory(parent.string()); !st) return st;
  return writeFile(path, dumpLenient(j, 2) + "\n");
}

Status writeOverlay(const std::string& path, const cv::Mat& image, const calibration::BoardObservation& obs) {
  std::vector<unsigned char> bytes;
  if (!gw::image::imencode(".png", calibration::drawObservation(image, obs), bytes))
    return makeError(path + ": could not encode the PNG image");
  return writeFile(path, std::string(bytes.begin(), bytes.end()));
}

std::string vectorText(const Eigen::Vector3d& v) {
  return "[" + formatFixed(v.x(), 4) + ", " + formatFixed(v.y(), 4) + ", " + formatFixed(v.z(), 4) + "]";
}

int boardCalibration(const QCommandLineParser& p, const calibration::BoardSpec& spec, const Intrinsics& K,
                     const std::string& out) {
  if (!p.isSet("board-in-base")) return usage("--image needs --board-in-base FILE.json ({\"board_to_base\": 4x4})");
  auto boardToBase = calibration::loadBoardToBase(opt(p, "board-in-base"));
  if (!boardToBase) return fail(boardToBase.error());
  const std::string imagePath = opt(p, "image");
  auto seen = observeFile(imagePath, K, spec);
  if (!seen) return fail(seen.error());
  const auto c = calibration::calibrateFromObservation(seen->observation, *boardToBase);
  if (auto st = writeJson(out, calibration::boardCalibrationJson(c, spec, imagePath)); !st) return fail(st.error());
  if (p.isSet("overlay"))
    if (auto st = writeOverlay(opt(p, "overlay"), seen->image, seen->observation); !st) return fail(st.error());
  std::printf("calibrated %s: %zu of %d corners (%d markers), reprojection error %s px\n", imagePath.c_str(),
              c.observation.corners.size(), spec.cornerCount(), c.observation.markers,
              formatFixed(c.observation.reprojectionErrorPx, 3).c_str());
  std::printf("  camera in the base frame at %s m, board %s m from the camera\n",
              vectorText(c.cameraToBase.translation()).c_str(),
              formatFixed(c.observation.boardToCamera.translation().norm(), 3).c_str());
  std::printf("wrote %s\n", out.c_str());
  return 0;
}

int handEyeCalibration(const QCommandLineParser& p, const calibration::BoardSpec& spec, const Intrinsics& K,
                       const std::string& out) {
  if (!p.isSet("images")) return usage("--hand-eye needs --images DIR (the folder of the board views)");
  auto poses = calibration::loadHandEyePoses(opt(p, "hand-eye"));
  if (!poses) return fail(poses.error());
  if (p.isSet("mode")) {
    auto mode = calibration::parseHandEyeMode(opt(p, "mode"));
    if (!mode) return usage("--mode: " + mode.error());
    poses->mode = *mode;
  }
  const std::string dir = opt(p, "images");
  std::vector<calibration::HandEyePair> pairs;
  double reprojection = 0;
  for (const auto& view : poses->views) {
    const std::string path = (std::filesystem::path(dir) / view.image).string();
    auto seen = observeFile(path, K, spec);
    if (!seen) {  // one bad view costs that view only; the solve says when too few are left
      std::fprintf(stderr, "groundwork: skipped %s\n", seen.error().c_str());
      continue;
    }
    pairs.push_back({view.gripperToBase, seen->observation.boardToCamera});
    reprojection += seen->observation.reprojectionErrorPx;
  }
  auto r = calibration::solveHandEye(pairs, poses->mode);
  if (!r) return fail(opt(p, "hand-eye") + ": " + r.error());
  const int n = static_cast<int>(pairs.size());
  if (auto st = writeJson(out, calibration::handEyeJson(*r, spec, n, reprojection / n)); !st) return fail(st.error());
  const bool inHand = r->mode == calibration::HandEyeMode::EyeInHand;
  std::printf("hand-eye (%s, %d of %zu views, %s): %s at %s m\n", calibration::handEyeModeText(r->mode).c_str(), n,
              poses->views.size(), r->method.c_str(), inHand ? "camera_to_gripper" : "camera_to_base",
              vectorText(r->cameraTransform.translation()).c_str());
  std::printf("  residual %s mm, %s degrees RMS (max %s mm, %s degrees); mean reprojection error %s px\n",
              formatFixed(r->residualTranslationMm, 3).c_str(), formatFixed(r->residualRotationDeg, 4).c_str(),
              formatFixed(r->maxTranslationMm, 3).c_str(), formatFixed(r->maxRotationDeg, 4).c_str(),
              formatFixed(reprojection / n, 3).c_str());
  std::printf("wrote %s\n", out.c_str());
  return 0;
}

int tableFrameGuess(const QCommandLineParser& p, const std::string& out) {
  const std::string input = opt(p, "table-frame");
  auto opened = document::openInput({input});
  if (!opened) return fail(opened.error());
  const int last = opened->source->frameCount() - 1;
  auto frame = opened->source->frame(opened->scene && opened->scene->isSequence ? 0 : last);
  if (!frame) return fail(frame.error());
  auto t = calibration::tableFrameFromFrame(*frame);
  if (!t) return fail(t.error());
  if (auto st = writeJson(out, calibration::tableFrameJson(*t, input)); !st) return fail(st.error());
  std::printf("table frame (GUESS) of %s: the camera %s m above the support plane\n", input.c_str(),
              formatFixed(t->cameraHeightM, 3).c_str());
  std::printf("  note: %s\n", calibration::kTableFrameNote);
  std::printf("wrote %s\n", out.c_str());
  return 0;
}

}  // namespace

int runCalibrate(int argc, char** argv) {
  QCommandLineParser p;
  p.addOptions({
      {"image", "An image of the ChArUco board lying at a known pose.", "FILE"},
      {"intrinsics", "fx,fy,cx,cy, an Open3D intrinsics JSON file or a ROS camera_info YAML.", "K"},
      {"board", "The board: charuco:COLSxROWS:SQUARE_M:MARKER_M:DICT (charuco:7x5:0.04:0.03:DICT_5X5_100).", "SPEC"},
      {"board-in-base", "JSON file {\"board_to_base\": 4x4}: the board's pose in the robot base frame.", "FILE"},
      {"overlay", "Also write the image with the detected corners drawn (PNG).", "FILE"},
      {"hand-eye", "Hand-eye calibration: {\"mode\", \"poses\": [{\"image\", \"gripper_to_base\"}]}.", "POSES.json"},
      {"images", "Hand-eye: the folder of the board views named in POSES.json.", "DIR"},
      {"mode", "Hand-eye: eye-in-hand (camera on the wrist) or eye-to-hand (board in the gripper).", "MODE"},
      {"table-frame", "A quick guess: the base frame on the support plane under the camera of this input "
                      "(a scene file, PCD, ...).", "FILE"},
      {"out", "The calibration file to write (JSON).", "FILE.json"},
  });
  if (auto code = parseOrExit(p, argumentsOf(argc, argv),
                              "Calibrates the camera to the robot base: a ChArUco board at a known pose (--image), "
                              "hand-eye pairs (--hand-eye), or a table-frame guess (--table-frame)."))
    return *code;
  if (!p.isSet("out")) return usage("--out FILE.json is required");
  const std::string out = opt(p, "out");
  const int modes = (p.isSet("image") ? 1 : 0) + (p.isSet("hand-eye") ? 1 : 0) + (p.isSet("table-frame") ? 1 : 0);
  if (modes != 1) return usage("give exactly one of --image FILE, --hand-eye POSES.json and --table-frame FILE");
  if (p.isSet("table-frame")) return tableFrameGuess(p, out);
  if (!p.isSet("board")) return usage("--board charuco:COLSxROWS:SQUARE_M:MARKER_M:DICT is required");
  if (!p.isSet("intrinsics")) return usage("--intrinsics fx,fy,cx,cy|FILE is required");
  auto spec = calibration::parseBoardSpec(opt(p, "board"));
  if (!spec) return usage("--board: " + spec.error());
  auto K = intrinsicsFrom(opt(p, "intrinsics"));
  if (!K) return fail(K.error());
  return p.isSet("image") ? boardCalibration(p, *spec, *K, out) : handEyeCalibration(p, *spec, *K, out);
}

}  // namespace gw::app
