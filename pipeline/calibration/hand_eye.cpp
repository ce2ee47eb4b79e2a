#include "calibration/hand_eye.h"

#include "core/files.h"
#include "core/json_geometry.h"
#include "core/json_limits.h"
#include "core/numbers.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <algorithm>
#include <cmath>
#include <set>

namespace gw::calibration {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::uint64_t kMaxPosesBytes = 16ull << 20;
constexpr std::size_t kMaxPairs = 1000;

cv::Mat toCv(const Eigen::Matrix3d& R) {
  cv::Mat m;
  cv::eigen2cv(R, m);
  return m;
}

cv::Mat toCv(const Eigen::Vector3d& t) { return (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z()); }

// The mean of rotations near each other (the chordal L2 mean, projected back onto SO(3)).
Eigen::Matrix3d meanRotation(const std::vector<Eigen::Isometry3d>& poses) {
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (const auto& T : poses) sum += T.linear();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(sum, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) *= -1;
    R = U * svd.matrixV().transpose();
  }
  return R;
}

}  // namespace

double rotationAngleDeg(const Eigen::Matrix3d& R) {
  const double c = std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c) * 180.0 / kPi;
}

Result<HandEyeMode> parseHandEyeMode(const std::string& text) {
  if (text == "eye-in-hand") return HandEyeMode::EyeInHand;
  if (text == "eye-to-hand") return HandEyeMode::EyeToHand;
  return makeError("hand-eye mode: expected eye-in-hand (the camera on the wrist) or eye-to-hand "
                   "(the camera fixed, the board in the gripper), not '" + text + "'");
}

std::string handEyeModeText(HandEyeMode mode) { return mode == HandEyeMode::EyeInHand ? "eye-in-hand" : "eye-to-hand"; }

Result<HandEyeResult> solveHandEye(const std::vector<HandEyePair>& pairs, HandEyeMode mode) {
  if (pairs.size() < 3)
    return makeError("hand-eye: " + std::to_string(pairs.size()) + " pose pairs; at least 3 are needed "
                     "(better 10 or more, the arm turned about different axes between them)");
  // The motions between poses must turn about two axes that are not parallel, else the
  // transform is not determined along the common axis.
  std::vector<Eigen::Vector3d> axes;
  for (std::size_t i = 1; i < pairs.size(); ++i) {
    const Eigen::AngleAxisd motion(Eigen::Matrix3d(pairs[0].gripperToBase.linear().transpose() * pairs[i].gripperToBase.linear()));
    if (motion.angle() * 180.0 / kPi > 2.0) axes.push_back(motion.axis());
  }
  bool twoAxes = false;
  for (std::size_t i = 0; i < axes.size() && !twoAxes; ++i)
    for (std::size_t j = i + 1; j < axes.size() && !twoAxes; ++j) twoAxes = axes[i].cross(axes[j]).norm() > std::sin(5.0 * kPi / 180.0);
  if (!twoAxes)
    return makeError("hand-eye: the arm's poses turn about one axis only (or by less than 2 degrees); "
                     "turn the wrist about at least two different axes between the views");
  std::vector<cv::Mat> Rg, tg, Rc, tc;
  for (const auto& p : pairs) {
    // Eye to hand: base_to_gripper in the place of gripper_to_base gives camera_to_base.
    const Eigen::Isometry3d g = mode == HandEyeMode::EyeInHand ? p.gripperToBase : p.gripperToBase.inverse();
    Rg.push_back(toCv(Eigen::Matrix3d(g.linear())));
    tg.push_back(toCv(Eigen::Vector3d(g.translation())));
    Rc.push_back(toCv(Eigen::Matrix3d(p.boardToCamera.linear())));
    tc.push_back(toCv(Eigen::Vector3d(p.boardToCamera.translation())));
  }
  HandEyeResult r;
  r.mode = mode;
  r.method = "Park";  // Park and Martin 1994: least squares on the rotations' logarithms
  cv::Mat R, t;
  try {
    cv::calibrateHandEye(Rg, tg, Rc, tc, R, t, cv::CALIB_HAND_EYE_PARK);
  } catch (const cv::Exception& e) {
    return makeError(std::string("hand-eye: OpenCV's calibrateHandEye failed (") + e.what() + ")");
  }
  Eigen::Matrix3d Re;
  Eigen::Vector3d te;
  cv::cv2eigen(R, Re);
  cv::cv2eigen(t, te);
  if (!Re.allFinite() || !te.allFinite()) return makeError("hand-eye: no solution (the poses are degenerate)");
  r.cameraTransform = Eigen::Isometry3d::Identity();
  r.cameraTransform.linear() = Re;
  r.cameraTransform.translation() = te;
  // The transform that should not change: board_to_base = gripper_to_base * camera_to_gripper *
  // board_to_camera (eye in hand), board_to_gripper = base_to_gripper * camera_to_base *
  // board_to_camera (eye to hand).
  std::vector<Eigen::Isometry3d> fixed;
  for (const auto& p : pairs) {
    const Eigen::Isometry3d g = mode == HandEyeMode::EyeInHand ? p.gripperToBase : p.gripperToBase.inverse();
    fixed.push_back(g * r.cameraTransform * p.boardToCamera);
  }
  Eigen::Vector3d meanT = Eigen::Vector3d::Zero();
  for (const auto& T : fixed) meanT += T.translation();
  meanT /= static_cast<double>(fixed.size());
  r.boardTransform = Eigen::Isometry3d::Identity();
  r.boardTransform.linear() = meanRotation(fixed);
  r.boardTransform.translation() = meanT;
  double sumT = 0, sumR = 0;
  for (const auto& T : fixed) {
    const double dt = (T.translation() - meanT).norm() * 1000.0;
    const double dr = rotationAngleDeg(r.boardTransform.linear().transpose() * T.linear());
    sumT += dt * dt;
    sumR += dr * dr;
    r.maxTranslationMm = std::max(r.maxTranslationMm, dt);
    r.maxRotationDeg = std::max(r.maxRotationDeg, dr);
  }
  r.residualTranslationMm = std::sqrt(sumT / static_cast<double>(fixed.size()));
  r.residualRotationDeg = std::sqrt(sumR / static_cast<double>(fixed.size()));
  return r;
}

Result<HandEyePoses> handEyePosesFromJson(const nlohmann::json& j, const std::string& what) {
  if (!j.is_object()) return makeError(what + ": expected an object {\"mode\", \"poses\": [...]}");
  for (const auto& [key, value] : j.items())
    if (key != "mode" && key != "poses") return makeError(what + ": unknown key '" + key + "' (expected mode, poses)");
  HandEyePoses out;
  if (j.contains("mode")) {
    if (!j["mode"].is_string()) return makeError(what + ": mode: expected \"eye-in-hand\" or \"eye-to-hand\"");
    auto mode = parseHandEyeMode(j["mode"].get<std::string>());
    if (!mode) return makeError(what + ": " + mode.error());
    out.mode = *mode;
  }
  if (!j.contains("poses") || !j["poses"].is_array())
    return makeError(what + ": poses: expected an array of {\"image\", \"gripper_to_base\"}");
  if (j["poses"].size() > kMaxPairs) return makeError(what + ": more than " + std::to_string(kMaxPairs) + " poses");
  std::set<std::string> seen;
  for (std::size_t i = 0; i < j["poses"].size(); ++i) {
    const auto& e = j["poses"][i];
    const std::string where = what + ": poses[" + std::to_string(i) + "]";
    if (!e.is_object() || !e.contains("image") || !e["image"].is_string() || !e.contains("gripper_to_base"))
      return makeError(where + ": expected {\"image\": FILE, \"gripper_to_base\": 4x4}");
    for (const auto& [key, value] : e.items())
      if (key != "image" && key != "gripper_to_base")
        return makeError(where + ": unknown key '" + key + "' (expected image, gripper_to_base)");
    auto T = transformFromJson(e["gripper_to_base"], where + ".gripper_to_base");
    if (!T) return Error{T.error()};
    HandEyeView v{e["image"].get<std::string>(), *T};
    if (v.image.empty()) return makeError(where + ".image: empty file name");
    if (!seen.insert(v.image).second) return makeError(where + ".image: '" + v.image + "' appears twice");
    out.views.push_back(v);
  }
  return out;
}

Result<HandEyePoses> loadHandEyePoses(const std::string& path) {
  auto text = readFile(path, kMaxPosesBytes);
  if (!text) return Error{text.error()};
  auto j = parseJsonBounded(*text, path);
  if (!j) return Error{j.error()};
  return handEyePosesFromJson(*j, path);
}

}  // namespace gw::calibration
