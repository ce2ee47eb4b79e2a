#include "worldgen/board_scene.h"

#include "core/files.h"
#include "core/json_geometry.h"
#include "core/json_limits.h"
#include "worldgen/random.h"
#include "worldgen/render.h"
#include "worldgen/writer.h"

#include "core/image_codecs.h"

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <vector>

namespace gw::worldgen {
namespace {

constexpr int kPixelsPerSquare = 120;  // the printed image's resolution: far finer than any camera pixel
const cv::Vec3b kBackOfBoard(128, 128, 128);

// Where the ray through (u, v) meets the board: the board coordinates (metres) and the depth.
struct BoardHit {
  bool hit = false;
  bool front = false;
  double x = 0, y = 0, z = 0;
};

class BoardTracer {
 public:
  BoardTracer(const Camera& camera, const calibration::BoardSpec& spec, const Eigen::Isometry3d& boardToCamera)
      : camera_(camera), spec_(spec), boardToCamera_(boardToCamera), cameraToBoard_(boardToCamera.inverse()),
        image_(calibration::boardImage(spec, kPixelsPerSquare)) {
    normal_ = boardToCamera.linear().col(2);
    offset_ = normal_.dot(boardToCamera.translation());
    front_ = offset_ > 0;  // the camera centre on the board's -z side
  }

  BoardHit trace(double u, double v) const {
    const Eigen::Vector3d d((u - camera_.cx) / camera_.fx, (v - camera_.cy) / camera_.fy, 1.0);
    const double nd = normal_.dot(d);
    BoardHit h;
    if (std::abs(nd) < 1e-12) return h;
    const double s = offset_ / nd;
    if (s <= 0) return h;
    const Eigen::Vector3d q = cameraToBoard_ * (s * d);
    if (q.x() < 0 || q.y() < 0 || q.x() >= spec_.widthM() || q.y() >= spec_.heightM()) return h;
    h.hit = true;
    h.front = front_;
    h.x = q.x();
    h.y = q.y();
    h.z = s;  // d has z = 1: s is the depth along the optical axis
    return h;
  }

  double printed(double x, double y) const {  // 0..255
    const int i = std::min(image_.cols - 1, static_cast<int>(x / spec_.squareM * kPixelsPerSquare));
    const int j = std::min(image_.rows - 1, static_cast<int>(y / spec_.squareM * kPixelsPerSquare));
    return image_.at<unsigned char>(j, i);
  }

 private:
  Camera camera_;
  calibration::BoardSpec spec_;
  Eigen::Isometry3d boardToCamera_, cameraToBoard_;
  cv::Mat image_;
  Eigen::Vector3d normal_;
  double offset_ = 0;
  bool front_ = true;
};

// Corners of the board the camera sees: inside the image, not hidden by what `depth` shows
// anywhere in the detector's window around them.
int visibleCorners(const Camera& camera, const calibration::BoardSpec& spec, const Eigen::Isometry3d& boardToCamera,
                   const cv::Mat& depth) {
  const BoardTracer tracer(camera, spec, boardToCamera);
  int n = 0;
  for (int r = 1; r < spec.rows; ++r)
    for (int c = 1; c < spec.columns; ++c) {
      const Eigen::Vector3d p = boardToCamera * Eigen::Vector3d(c * spec.squareM, r * spec.squareM, 0);
      if (p.z() <= 0) continue;
      const double u = camera.fx * p.x() / p.z() + camera.cx, v = camera.fy * p.y() / p.z() + camera.cy;
      const int iu = static_cast<int>(std::lround(u)), iv = static_cast<int>(std::lround(v));
      if (iu < 4 || iv < 4 || iu >= camera.width - 4 || iv >= camera.height - 4) continue;
      bool hidden = false;
      for (int dv = -4; dv <= 4 && !hidden; ++dv)
        for (int du = -4; du <= 4 && !hidden; ++du) {
          const float z = depth.empty() ? 0.0f : depth.at<float>(iv + dv, iu + du);
          const BoardHit h = tracer.trace(iu + du, iv + dv);
          hidden = !h.hit || !h.front || (z > 0 && z < h.z - 0.001);
        }
      n += hidden ? 0 : 1;
    }
  return n;
}

}  // namespace

void drawBoard(cv::Mat& bgr, const cv::Mat& depth, const Camera& camera, const calibration::BoardSpec& spec,
               const Eigen::Isometry3d& boardToCamera, int raysPerSide) {
  const BoardTracer tracer(camera, spec, boardToCamera);
  const int n = std::max(1, raysPerSide);
  const double rays = static_cast<double>(n * n);
  for (int v = 0; v < bgr.rows; ++v)
    for (int u = 0; u < bgr.cols; ++u) {
      const float behind = depth.empty() ? 0.0f : depth.at<float>(v, u);
      cv::Vec3b& px = bgr.at<cv::Vec3b>(v, u);
      double sum[3] = {0, 0, 0};
      int onBoard = 0;
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const BoardHit h = tracer.trace(u + (i + 0.5) / n - 0.5, v + (j + 0.5) / n - 0.5);
          // The board lies on what is behind it or in front: hidden only by something nearer.
          if (!h.hit || (behind > 0 && h.z > behind + 0.001)) {
            for (int c = 0; c < 3; ++c) sum[c] += px[c];
            continue;
          }
          ++onBoard;
          if (!h.front) {
            for (int c = 0; c < 3; ++c) sum[c] += kBackOfBoard[c];
            continue;
          }
          const double ink = tracer.printed(h.x, h.y) / 255.0;  // 1 white paper, 0 black print
          const double level = 18.0 + ink * (232.0 - 18.0);
          for (int c = 0; c < 3; ++c) sum[c] += level;
        }
      if (onBoard == 0) continue;
      for (int c = 0; c < 3; ++c) px[c] = cv::saturate_cast<unsigned char>(sum[c] / rays);
    }
}

cv::Mat renderBoardImage(const Camera& camera, const calibration::BoardSpec& spec, const Eigen::Isometry3d& boardToCamera) {
  cv::Mat bgr(camera.height, camera.width, CV_8UC3);
  for (int v = 0; v < bgr.rows; ++v)
    for (int u = 0; u < bgr.cols; ++u) {
      const double shade = 90.0 + 50.0 * u / std::max(1, bgr.cols - 1) + 30.0 * v / std::max(1, bgr.rows - 1);
      bgr.at<cv::Vec3b>(v, u) = cv::Vec3b(cv::saturate_cast<unsigned char>(shade * 0.9),
                                          cv::saturate_cast<unsigned char>(shade),
                                          cv::saturate_cast<unsigned char>(shade * 1.05));
    }
  drawBoard(bgr, cv::Mat(), camera, spec, boardToCamera);
  return bgr;
}

BoardInCell placeBoardInCell(const WorkCell& cell, const calibration::BoardSpec& spec) {
  const RenderedView view = renderView(cell);
  const Camera& cam = cell.camera;
  SeededRandom rng(cell.seed * 0x2545F4914F6CDD1Dull + 0xB0A2D);
  const double yaw = rng.uniform(-12.0, 12.0) * 3.14159265358979323846 / 180.0;
  // The board's x along the camera's right, on the table; printed face up (board z down).
  Eigen::Vector3d right = cam.cameraToBase.linear().col(0);
  right.z() = 0;
  right.normalize();
  const Eigen::Vector3d x = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * right;
  const Eigen::Vector3d z(0, 0, -1);
  const Eigen::Vector3d y = z.cross(x);
  BoardInCell best;
  best.visibleCorners = -1;
  // Candidate centres: the table points seen at these image positions, nearest the camera first
  // (where the board looks largest); the first with every corner in view wins, else the one
  // with the most.
  const double candidates[][2] = {{0.50, 0.80}, {0.30, 0.80}, {0.70, 0.80}, {0.40, 0.74}, {0.60, 0.74},
                                  {0.22, 0.74}, {0.78, 0.74}, {0.50, 0.68}, {0.30, 0.68}, {0.70, 0.68},
                                  {0.50, 0.60}, {0.30, 0.60}, {0.70, 0.60}};
  for (const auto& at : candidates) {
    const int u = static_cast<int>(at[0] * cam.width), v = static_cast<int>(at[1] * cam.height);
    const Eigen::Vector3d& p = view.basePoints[static_cast<std::size_t>(v) * static_cast<std::size_t>(cam.width) +
                                               static_cast<std::size_t>(u)];
    if (!p.allFinite() || std::abs(p.z()) > 1e-6 || view.labels.at<unsigned char>(v, u) != 0) continue;
    Eigen::Isometry3d boardToBase = Eigen::Isometry3d::Identity();
    boardToBase.linear().col(0) = x;
    boardToBase.linear().col(1) = y;
    boardToBase.linear().col(2) = z;
    boardToBase.translation() = Eigen::Vector3d(p.x(), p.y(), 0.0) - x * spec.widthM() / 2 - y * spec.heightM() / 2;
    const Eigen::Isometry3d boardToCamera = cam.cameraToBase.inverse() * boardToBase;
    const int seen = visibleCorners(cam, spec, boardToCamera, view.trueDepth);
    if (seen > best.visibleCorners) {
      best.visibleCorners = seen;
      best.boardToBase = boardToBase;
    }
    if (seen == spec.cornerCount()) break;
  }
  best.bgr = view.bgr.clone();
  if (best.visibleCorners < 0) {  // no table point among the candidates: the board is not placed
    best.visibleCorners = 0;
    return best;
  }
  drawBoard(best.bgr, view.trueDepth, cam, spec, cam.cameraToBase.inverse() * best.boardToBase);
  return best;
}

namespace {

Eigen::Isometry3d wristCamera() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(1.55, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.08, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.03, -0.015, 0.06);  // 6 cm ahead of the flange, a little aside
  return T;
}

}  // namespace

const Eigen::Isometry3d kWristCameraToGripper = wristCamera();

Status writeHandEyeViews(const WorkCell& cell, const calibration::BoardSpec& spec, int views, const std::string& dir) {
  if (auto st = ensureDirectory(dir); !st) return st;
  const BoardInCell board = placeBoardInCell(cell, spec);
  if (board.visibleCorners == 0)
    return makeError(dir + ": no place on the table where the camera sees the board " + calibration::boardSpecText(spec));
  SeededRandom rng(cell.seed * 0x9E3779B97F4A7C15ull + 0x4A2D);
  nlohmann::json poses = nlohmann::json::array();
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  for (int i = 0; i < views; ++i) {
    const double distance = rng.uniform(0.45, 0.65);
    const Eigen::Vector3d axis = Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), 0).normalized();
    Eigen::Isometry3d boardToCamera = Eigen::Isometry3d::Identity();
    boardToCamera.linear() = (Eigen::AngleAxisd(rng.uniform(10, 40) * kDeg, axis) *
                              Eigen::AngleAxisd(rng.uniform(-180, 180) * kDeg, Eigen::Vector3d::UnitZ()))
                                 .toRotationMatrix();
    boardToCamera.translation() = Eigen::Vector3d(rng.uniform(-0.03, 0.03), rng.uniform(-0.03, 0.03), distance) -
                                  boardToCamera.linear() * Eigen::Vector3d(spec.widthM() / 2, spec.heightM() / 2, 0);
    WorkCell seen = cell;
    seen.camera.cameraToBase = board.boardToBase * boardToCamera.inverse();
    RenderedView view = renderView(seen);
    drawBoard(view.bgr, view.trueDepth, seen.camera, spec, boardToCamera);
    const std::string name = "view" + std::to_string(i) + ".png";
    if (auto st = writePng(dir + "/" + name, view.bgr); !st) return st;
    const Eigen::Isometry3d gripperToBase = seen.camera.cameraToBase * kWristCameraToGripper.inverse();
    poses.push_back({{"image", name}, {"gripper_to_base", toJson(gripperToBase)}});
  }
  const nlohmann::json file = {{"mode", "eye-in-hand"}, {"poses", poses}};
  if (auto st = writeFile(dir + "/poses.json", dumpLenient(file, 2) + "\n"); !st) return st;
  const nlohmann::json truth = {{"camera_to_gripper", toJson(kWristCameraToGripper)},
                                {"board_to_base", toJson(board.boardToBase)},
                                {"board", calibration::boardSpecText(spec)}};
  return writeFile(dir + "/truth.json", dumpLenient(truth, 2) + "\n");
}

Status writeBoardCell(const WorkCell& cell, const calibration::BoardSpec& spec, const std::string& dir) {
  if (auto st = ensureDirectory(dir); !st) return st;
  const BoardInCell board = placeBoardInCell(cell, spec);
  if (board.visibleCorners == 0)
    return makeError(dir + ": no place on the table where the camera sees the board " + calibration::boardSpecText(spec));
  const Camera& cam = cell.camera;
  if (auto st = writePng(dir + "/board.png", board.bgr); !st) return st;
  const nlohmann::json intrinsics = {{"width", cam.width},
                                     {"height", cam.height},
                                     {"intrinsic_matrix", {cam.fx, 0, 0, 0, cam.fy, 0, cam.cx, cam.cy, 1}}};
  if (auto st = writeFile(dir + "/intrinsics.json", dumpLenient(intrinsics, 2) + "\n"); !st) return st;
  const nlohmann::json pose = {{"board_to_base", toJson(board.boardToBase)}, {"board", calibration::boardSpecText(spec)}};
  if (auto st = writeFile(dir + "/board_to_base.json", dumpLenient(pose, 2) + "\n"); !st) return st;
  const nlohmann::json truth = {{"camera_to_base", toJson(cam.cameraToBase)},
                                {"board_to_camera", toJson(cam.cameraToBase.inverse() * board.boardToBase)},
                                {"board_to_base", toJson(board.boardToBase)},
                                {"board", calibration::boardSpecText(spec)},
                                {"visible_corners", board.visibleCorners}};
  return writeFile(dir + "/board_truth.json", dumpLenient(truth, 2) + "\n");
}

}  // namespace gw::worldgen
