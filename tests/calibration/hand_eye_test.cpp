// Hand-eye calibration on synthetic pose pairs with a known answer: exact pairs give the
// camera-to-gripper (eye in hand) or camera-to-base (eye to hand) transform back to numerical
// precision with a zero residual; pairs whose board poses come from rendered views (the board
// found in the image, not given) give it within 3 mm and 0.3 degrees; degenerate motions and bad
// POSES.json files are refused with the reason.
#include "calibration/board_pose.h"
#include "calibration/charuco_board.h"
#include "calibration/hand_eye.h"
#include "core/files.h"
#include "support/test_main.h"
#include "worldgen/board_scene.h"
#include "worldgen/random.h"

#include <QtTest/QtTest>

#include <cmath>

namespace hand_eye_test {

using namespace gw;

namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Isometry3d pose(double rx, double ry, double rz, double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

double mmBetween(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm() * 1000;
}
double degBetween(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return calibration::rotationAngleDeg(a.linear().transpose() * b.linear());
}

// The camera on the wrist: 6 cm ahead of the flange, 3 cm aside, turned a little.
const Eigen::Isometry3d kCameraToGripper = pose(0.05, -0.08, 1.55, 0.03, -0.015, 0.06);
const Eigen::Isometry3d kBoardToBase = pose(kPi, 0, 0.2, 0.45, -0.10, 0.0);  // face up on the table

// Board poses seen from the wrist: the camera 0.45-0.65 m from the board, looking at it from
// different sides (so the wrist turns about different axes).
std::vector<Eigen::Isometry3d> viewsOfTheBoard(const calibration::BoardSpec& s, int n, std::uint64_t seed) {
  worldgen::SeededRandom rng(seed);
  std::vector<Eigen::Isometry3d> views;
  for (int i = 0; i < n; ++i) {
    const double d = rng.uniform(0.45, 0.65);
    const Eigen::Vector3d axis(rng.uniform(-1, 1), rng.uniform(-1, 1), 0);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = (Eigen::AngleAxisd(rng.uniform(10, 40) * kPi / 180, axis.normalized()) *
                  Eigen::AngleAxisd(rng.uniform(-kPi, kPi), Eigen::Vector3d::UnitZ()))
                     .toRotationMatrix();
    T.translation() = Eigen::Vector3d(rng.uniform(-0.03, 0.03), rng.uniform(-0.03, 0.03), d) -
                      T.linear() * Eigen::Vector3d(s.widthM() / 2, s.heightM() / 2, 0);
    views.push_back(T);
  }
  return views;
}

}  // namespace

class HandEyeTest : public QObject {
  Q_OBJECT

 private slots:
  void exact_eye_in_hand_pairs_give_the_camera_on_the_wrist_back() {
    const auto s = *calibration::parseBoardSpec("charuco:7x5:0.04:0.03:DICT_5X5_100");
    std::vector<calibration::HandEyePair> pairs;
    for (const auto& boardToCamera : viewsOfTheBoard(s, 8, 3)) {
      const Eigen::Isometry3d gripperToBase = kBoardToBase * boardToCamera.inverse() * kCameraToGripper.inverse();
      pairs.push_back({gripperToBase, boardToCamera});
    }
    auto r = calibration::solveHandEye(pairs, calibration::HandEyeMode::EyeInHand);
    QVERIFY2(r, r ? "" : r.error().c_str());
    QVERIFY(mmBetween(r->cameraTransform, kCameraToGripper) < 1e-3);
    QVERIFY(degBetween(r->cameraTransform, kCameraToGripper) < 1e-3);
    QVERIFY(mmBetween(r->boardTransform, kBoardToBase) < 1e-3);
    QVERIFY(r->residualTranslationMm < 1e-3 && r->residualRotationDeg < 1e-3);
  }

  void exact_eye_to_hand_pairs_give_the_fixed_camera_back() {
    const Eigen::Isometry3d cameraToBase = pose(-2.2, 0.1, 1.6, 1.2, 0.25, 0.75);
    const Eigen::Isometry3d boardToGripper = pose(0.1, 0.05, 0.3, 0.0, 0.02, 0.08);
    worldgen::SeededRandom rng(5);
    std::vector<calibration::HandEyePair> pairs;
    for (int i = 0; i < 9; ++i) {
      const Eigen::Isometry3d gripperToBase = pose(kPi + rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5),
                                                   rng.uniform(-1, 1), rng.uniform(0.3, 0.6),
                                                   rng.uniform(-0.2, 0.3), rng.uniform(0.1, 0.4));
      pairs.push_back({gripperToBase, cameraToBase.inverse() * gripperToBase * boardToGripper});
    }
    auto r = calibration::solveHandEye(pairs, calibration::HandEyeMode::EyeToHand);
    QVERIFY2(r, r ? "" : r.error().c_str());
    QVERIFY(mmBetween(r->cameraTransform, cameraToBase) < 1e-3);
    QVERIFY(degBetween(r->cameraTransform, cameraToBase) < 1e-3);
    QVERIFY(mmBetween(r->boardTransform, boardToGripper) < 1e-3);
  }

  // The board poses found in rendered images (as the command does it), not given: the
  // transform within 3 mm and 0.3 degrees, the residual a few tenths of a millimetre.
  void rendered_views_give_the_camera_on_the_wrist_within_3_mm_and_0_3_degrees() {
    const auto s = *calibration::parseBoardSpec("charuco:7x5:0.04:0.03:DICT_5X5_100");
    const worldgen::Camera camera;
    Intrinsics K;
    K.fx = camera.fx, K.fy = camera.fy, K.cx = camera.cx, K.cy = camera.cy, K.width = camera.width, K.height = camera.height;
    double worstMm = 0, worstDeg = 0;
    for (std::uint64_t seed : {11u, 12u, 13u}) {
      std::vector<calibration::HandEyePair> pairs;
      int view = 0;
      for (const auto& truth : viewsOfTheBoard(s, 12, seed)) {
        const Eigen::Isometry3d gripperToBase = kBoardToBase * truth.inverse() * kCameraToGripper.inverse();
        const cv::Mat image = worldgen::renderBoardImage(camera, s, truth);
        auto obs = calibration::observeBoard(image, K, s, "view " + std::to_string(view++));
        QVERIFY2(obs, obs ? "" : obs.error().c_str());
        pairs.push_back({gripperToBase, obs->boardToCamera});
      }
      auto r = calibration::solveHandEye(pairs, calibration::HandEyeMode::EyeInHand);
      QVERIFY2(r, r ? "" : r.error().c_str());
      const double mm = mmBetween(r->cameraTransform, kCameraToGripper), deg = degBetween(r->cameraTransform, kCameraToGripper);
      QVERIFY2(mm < 3.0, std::to_string(mm).c_str());
      QVERIFY2(deg < 0.3, std::to_string(deg).c_str());
      QVERIFY(r->residualTranslationMm < 3.0);
      worstMm = std::max(worstMm, mm);
      worstDeg = std::max(worstDeg, deg);
      qInfo("seed %d: %.3f mm, %.4f deg off; residual %.3f mm, %.4f deg RMS", int(seed), mm, deg,
            r->residualTranslationMm, r->residualRotationDeg);
    }
    qInfo("hand-eye from 12 rendered views: worst %.3f mm, %.4f deg", worstMm, worstDeg);
  }

  void degenerate_motions_are_refused_with_the_reason() {
    std::vector<calibration::HandEyePair> two(2);
    auto r = calibration::solveHandEye(two, calibration::HandEyeMode::EyeInHand);
    QVERIFY(!r);
    QVERIFY2(r.error().find("at least 3 are needed") != std::string::npos, r.error().c_str());
    std::vector<calibration::HandEyePair> oneAxis;
    for (int i = 0; i < 5; ++i)
      oneAxis.push_back({pose(0, 0, 0.3 * i, 0.4, 0.1 * i, 0.3), kCameraToGripper.inverse() * pose(0, 0, 0.3 * i, 0.4, 0, 0.3)});
    r = calibration::solveHandEye(oneAxis, calibration::HandEyeMode::EyeInHand);
    QVERIFY(!r);
    QVERIFY2(r.error().find("one axis only") != std::string::npos, r.error().c_str());
  }

  void poses_files_are_read_and_bad_ones_say_where() {
    const std::string identity = "[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]";
    auto ok = calibration::handEyePosesFromJson(
        nlohmann::json::parse("{\"mode\": \"eye-to-hand\", \"poses\": [{\"image\": \"a.png\", \"gripper_to_base\": " +
                              identity + "}]}"),
        "poses.json");
    QVERIFY2(ok, ok ? "" : ok.error().c_str());
    QVERIFY(ok->mode == calibration::HandEyeMode::EyeToHand);
    QCOMPARE(ok->views.size(), std::size_t(1));
    const std::pair<std::string, const char*> bad[] = {
        {"{\"mode\": \"wrist\", \"poses\": []}", "poses.json: hand-eye mode: expected eye-in-hand"},
        {"{\"poses\": [{\"image\": \"a.png\"}]}", "poses.json: poses[0]: expected {\"image\""},
        {"{\"poses\": [{\"image\": \"a.png\", \"gripper_to_base\": [1, 2]}]}", "poses[0].gripper_to_base: expected 16 numbers"},
        {"{\"poses\": [{\"image\": \"a.png\", \"gripper_to_base\": " + identity + "}, {\"image\": \"a.png\", \"gripper_to_base\": " + identity + "}]}",
         "poses[1].image: 'a.png' appears twice"},
        {"{\"pose\": []}", "unknown key 'pose'"},
    };
    for (const auto& [text, reason] : bad) {
      auto r = calibration::handEyePosesFromJson(nlohmann::json::parse(text), "poses.json");
      QVERIFY2(!r, text.c_str());
      QVERIFY2(r.error().find(reason) != std::string::npos, r.error().c_str());
    }
  }
};

GW_TEST_GUILESS_MAIN(HandEyeTest)

}  // namespace hand_eye_test

#include "hand_eye_test.moc"
