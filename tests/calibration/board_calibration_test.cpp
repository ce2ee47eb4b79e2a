// Calibration from ChArUco boards rendered at exactly known poses (worldgen/board_scene.h): the
// camera-to-base transform within 3 mm and 0.3 degrees over many poses and seeds, alone and on
// the table of a work cell; too few corners refused with the reason and the image's name; board
// specs refused with what was expected; the table-frame guess; a calibration file read back.
#include "calibration/board_pose.h"
#include "calibration/calibration_json.h"
#include "calibration/charuco_board.h"
#include "calibration/rebased_source.h"
#include "calibration/table_frame.h"
#include "core/files.h"
#include "core/json_limits.h"
#include "sensors/camera_to_base_file.h"
#include "support/scratch.h"
#include "support/test_main.h"
#include "worldgen/board_scene.h"
#include "worldgen/cell.h"
#include "worldgen/random.h"

#include <QtTest/QtTest>

#include <cmath>
#include <filesystem>

namespace board_calibration_test {

using namespace gw;

namespace {

constexpr double kPi = 3.14159265358979323846;

Intrinsics intrinsicsOf(const worldgen::Camera& c) {
  Intrinsics K;
  K.fx = c.fx, K.fy = c.fy, K.cx = c.cx, K.cy = c.cy, K.width = c.width, K.height = c.height;
  return K;
}

double angleDeg(const Eigen::Matrix3d& R) {
  return std::acos(std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0)) * 180.0 / kPi;
}

calibration::BoardSpec spec(const std::string& text) {
  auto s = calibration::parseBoardSpec(text);
  if (!s) qFatal("%s", s.error().c_str());
  return *s;
}

// A board pose facing the camera: centred `distance` ahead, tilted `tiltDeg` about a random axis
// in the image plane, turned `spinDeg` in its own plane, shifted so that it stays in view.
Eigen::Isometry3d facingPose(const calibration::BoardSpec& s, double distance, double tiltDeg, double spinDeg,
                             const Eigen::Vector2d& shift, double tiltAxisDeg) {
  const Eigen::Vector3d axis(std::cos(tiltAxisDeg * kPi / 180), std::sin(tiltAxisDeg * kPi / 180), 0);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(tiltDeg * kPi / 180, axis).toRotationMatrix() *
                            Eigen::AngleAxisd(spinDeg * kPi / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;  // board z along the optical axis: the camera sees the printed face
  const Eigen::Vector3d centre(shift.x() * distance, shift.y() * distance, distance);
  T.translation() = centre - R * Eigen::Vector3d(s.widthM() / 2, s.heightM() / 2, 0);
  return T;
}

}  // namespace

class BoardCalibrationTest : public QObject {
  Q_OBJECT

 private slots:
  void board_specs_parse_and_bad_ones_say_what_was_expected() {
    const auto s = spec("charuco:7x5:0.04:0.03:DICT_5X5_100");
    QCOMPARE(s.columns, 7);
    QCOMPARE(s.rows, 5);
    QCOMPARE(s.squareM, 0.04);
    QCOMPARE(s.markerM, 0.03);
    QCOMPARE(s.cornerCount(), 24);
    QCOMPARE(calibration::boardSpecText(s), std::string("charuco:7x5:0.04:0.03:DICT_5X5_100"));
    const std::pair<const char*, const char*> bad[] = {
        {"aruco:7x5:0.04:0.03:DICT_5X5_100", "expected charuco:COLSxROWS"},
        {"charuco:7by5:0.04:0.03:DICT_5X5_100", "is not COLSxROWS"},
        {"charuco:2x5:0.04:0.03:DICT_5X5_100", "[3, 64]"},
        {"charuco:7x5:0,04:0.03:DICT_5X5_100", "square size"},
        {"charuco:7x5:0.04:0.05:DICT_5X5_100", "below the square's"},
        {"charuco:7x5:0.04:0.03:DICT_9X9_100", "unknown dictionary 'DICT_9X9_100'"},
        {"charuco:12x12:0.04:0.03:DICT_4X4_50", "more than DICT_4X4_50 holds"},
    };
    for (const auto& [text, reason] : bad) {
      const auto r = calibration::parseBoardSpec(text);
      QVERIFY2(!r, text);
      QVERIFY2(r.error().find(reason) != std::string::npos, r.error().c_str());
    }
  }

  // 42 poses from 0.4 m to 0.95 m, tilted up to 50 degrees, on three boards: the board's pose in
  // the camera frame within 3 mm and 0.3 degrees, and the reprojection error small. (Farther, a
  // board of 3-4 cm squares nearly facing the camera is at the limit: beyond 1 m, tilted under
  // 15 degrees, its rotation came out up to 0.56 degrees off.)
  void rendered_boards_give_the_pose_within_3_mm_and_0_3_degrees() {
    const worldgen::Camera camera;  // 640 x 480, f = 525
    const std::pair<const char*, double> boards[] = {{"charuco:7x5:0.04:0.03:DICT_5X5_100", 0.45},
                                                     {"charuco:9x6:0.03:0.022:DICT_4X4_50", 0.40},
                                                     {"charuco:5x5:0.06:0.045:DICT_6X6_250", 0.55}};
    double worstMm = 0, worstDeg = 0, worstPx = 0;
    int poses = 0;
    for (const auto& [text, nearest] : boards) {
      const auto s = spec(text);
      for (std::uint64_t seed = 1; seed <= 14; ++seed) {
        worldgen::SeededRandom rng(seed * 7919 + static_cast<std::uint64_t>(s.columns));
        const double distance = rng.uniform(nearest, 0.95);
        const double tilt = rng.uniform(0, 50), spin = rng.uniform(-180, 180), axis = rng.uniform(0, 360);
        const Eigen::Vector2d shift(rng.uniform(-0.12, 0.12), rng.uniform(-0.08, 0.08));
        const Eigen::Isometry3d truth = facingPose(s, distance, tilt, spin, shift, axis);
        const cv::Mat image = worldgen::renderBoardImage(camera, s, truth);
        const std::string name = std::string(text) + " seed " + std::to_string(seed);
        auto obs = calibration::observeBoard(image, intrinsicsOf(camera), s, name);
        QVERIFY2(obs, obs ? "" : obs.error().c_str());
        const Eigen::Isometry3d error = truth.inverse() * obs->boardToCamera;
        // Translation error at the board's centre (where an error of the origin shows undiluted by
        // a rotation about a far corner would be unfair to either).
        const Eigen::Vector3d centre(s.widthM() / 2, s.heightM() / 2, 0);
        const double mm = ((obs->boardToCamera * centre) - (truth * centre)).norm() * 1000;
        const double originMm = (obs->boardToCamera.translation() - truth.translation()).norm() * 1000;
        const double deg = angleDeg(error.linear());
        QVERIFY2(mm < 3.0 && originMm < 3.0, (name + ": " + std::to_string(originMm) + " mm").c_str());
        QVERIFY2(deg < 0.3, (name + ": " + std::to_string(deg) + " degrees").c_str());
        QVERIFY2(obs->reprojectionErrorPx < 0.5, (name + ": " + std::to_string(obs->reprojectionErrorPx) + " px").c_str());
        QVERIFY(static_cast<int>(obs->corners.size()) >= calibration::kMinCorners);
        worstMm = std::max({worstMm, mm, originMm});
        worstDeg = std::max(worstDeg, deg);
        worstPx = std::max(worstPx, obs->reprojectionErrorPx);
        ++poses;
      }
    }
    qInfo("%d rendered poses: worst translation %.3f mm, rotation %.4f deg, reprojection %.3f px", poses, worstMm,
          worstDeg, worstPx);
  }

  // The board on the table of 24 generated cells (tasks 1-4, seeds 1-6), partly hidden where
  // objects stand on it: camera_to_base = board_to_base * inverse(board_to_camera) within 3 mm
  // and 0.3 degrees of the cell's true camera pose.
  void a_board_on_the_cell_table_gives_camera_to_base_within_3_mm_and_0_3_degrees() {
    const auto s = spec("charuco:7x5:0.04:0.03:DICT_5X5_100");
    double worstMm = 0, worstDeg = 0, worstPx = 0;
    int cells = 0;
    for (int task = 1; task <= 4; ++task)
      for (std::uint64_t seed = 1; seed <= 6; ++seed) {
        const worldgen::WorkCell cell = worldgen::makeWorkCell(task, seed);
        const worldgen::BoardInCell board = worldgen::placeBoardInCell(cell, s);
        QVERIFY(board.visibleCorners >= calibration::kMinCorners);
        const std::string name = "task " + std::to_string(task) + " seed " + std::to_string(seed);
        auto obs = calibration::observeBoard(board.bgr, intrinsicsOf(cell.camera), s, name);
        QVERIFY2(obs, obs ? "" : obs.error().c_str());
        const auto c = calibration::calibrateFromObservation(*obs, board.boardToBase);
        const Eigen::Isometry3d& truth = cell.camera.cameraToBase;
        const double mm = (c.cameraToBase.translation() - truth.translation()).norm() * 1000;
        const double deg = angleDeg(truth.linear().transpose() * c.cameraToBase.linear());
        QVERIFY2(mm < 3.0, (name + ": " + std::to_string(mm) + " mm").c_str());
        QVERIFY2(deg < 0.3, (name + ": " + std::to_string(deg) + " degrees").c_str());
        worstMm = std::max(worstMm, mm);
        worstDeg = std::max(worstDeg, deg);
        worstPx = std::max(worstPx, obs->reprojectionErrorPx);
        ++cells;
      }
    qInfo("%d cells: worst camera_to_base translation %.3f mm, rotation %.4f deg, reprojection %.3f px", cells,
          worstMm, worstDeg, worstPx);
  }

  void too_few_corners_are_refused_with_the_image_and_the_reason() {
    const worldgen::Camera camera;
    const auto s = spec("charuco:7x5:0.04:0.03:DICT_5X5_100");
    // The board far off to the side: only its edge is in the image.
    Eigen::Isometry3d offside = facingPose(s, 0.6, 0, 0, {0, 0}, 0);
    offside.translation().x() += 0.52;
    const cv::Mat edge = worldgen::renderBoardImage(camera, s, offside);
    auto r = calibration::observeBoard(edge, intrinsicsOf(camera), s, "edge.png");
    QVERIFY(!r);
    QVERIFY2(r.error().rfind("edge.png: too few ChArUco corners", 0) == 0, r.error().c_str());
    QVERIFY2(r.error().find("at least 6 are needed") != std::string::npos, r.error().c_str());
    // No board at all.
    const cv::Mat plain(480, 640, CV_8UC3, cv::Scalar(120, 130, 140));
    r = calibration::observeBoard(plain, intrinsicsOf(camera), s, "plain.png");
    QVERIFY(!r);
    QVERIFY2(r.error().find("0 of 24 found (0 markers decoded)") != std::string::npos, r.error().c_str());
    // A board of another dictionary than the one named.
    const cv::Mat other = worldgen::renderBoardImage(camera, spec("charuco:7x5:0.04:0.03:DICT_6X6_250"),
                                                     facingPose(s, 0.6, 10, 0, {0, 0}, 0));
    r = calibration::observeBoard(other, intrinsicsOf(camera), s, "other.png");
    QVERIFY(!r);
    QVERIFY2(r.error().find("DICT_5X5_100") != std::string::npos, r.error().c_str());
  }

  void the_calibration_json_carries_the_transform_the_error_and_the_corners() {
    const worldgen::WorkCell cell = worldgen::makeWorkCell(1, 1);
    const auto s = spec("charuco:7x5:0.04:0.03:DICT_5X5_100");
    const auto board = worldgen::placeBoardInCell(cell, s);
    auto obs = calibration::observeBoard(board.bgr, intrinsicsOf(cell.camera), s, "board.png");
    QVERIFY(obs);
    const auto c = calibration::calibrateFromObservation(*obs, board.boardToBase);
    const nlohmann::json j = calibration::boardCalibrationJson(c, s, "board.png");
    QCOMPARE(j["guess"].get<bool>(), false);
    QCOMPARE(j["corners"].size(), obs->corners.size());
    QVERIFY(j["reprojection_error_px"].get<double>() < 0.5);
    const std::string path = std::string(gw::test::scratchDir()) + "/calibration.json";
    QVERIFY(ensureDirectory(gw::test::scratchDir()));
    QVERIFY(writeFile(path, dumpLenient(j, 2)));
    auto back = sensors::loadCameraToBaseFile(path);
    QVERIFY2(back, back ? "" : back.error().c_str());
    QVERIFY(!back->guess);
    QVERIFY((back->cameraToBase.matrix() - c.cameraToBase.matrix()).norm() < 1e-9);
    // A drawn overlay: the image with the corners marked differs from the image.
    const cv::Mat drawn = calibration::drawObservation(board.bgr, *obs);
    QCOMPARE(drawn.size(), board.bgr.size());
    QVERIFY(cv::norm(drawn, board.bgr, cv::NORM_L1) > 0);
  }

  void bad_camera_to_base_files_name_the_file_and_the_key() {
    QVERIFY(ensureDirectory(gw::test::scratchDir()));
    const std::string dir = gw::test::scratchDir();
    const std::pair<const char*, const char*> bad[] = {
        {"{\"camera_to_base\": [[1,0,0],[0,1,0],[0,0,1]]}", "camera_to_base: every row must have 4 numbers"},
        {"{\"transform\": []}", "expected {\"camera_to_base\": 4x4"},
        {"{\"camera_to_base\": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]], \"guess\": \"yes\"}", "guess: expected true or false"},
        {"[[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]", "not a rotation matrix"},
    };
    int i = 0;
    for (const auto& [text, reason] : bad) {
      const std::string path = dir + "/bad" + std::to_string(i++) + ".json";
      QVERIFY(writeFile(path, text));
      auto r = sensors::loadCameraToBaseFile(path);
      QVERIFY2(!r, text);
      QVERIFY2(r.error().rfind(path, 0) == 0 && r.error().find(reason) != std::string::npos, r.error().c_str());
    }
  }

  // The guess: the frame's support plane becomes z = 0, the camera sits at x 0, y 0.5 at its
  // height, x points where the camera looks (the table point it looks at lands in the safe zone's
  // x, y in [0, 1]); the JSON says it is a guess.
  void the_table_frame_puts_the_support_plane_at_z_0_under_the_camera() {
    const worldgen::WorkCell cell = worldgen::makeWorkCell(1, 3);
    // The cell's table in the camera frame: z = 0 in the base frame.
    const Eigen::Isometry3d baseToCamera = cell.camera.cameraToBase.inverse();
    const Eigen::Vector3d n = baseToCamera.linear() * Eigen::Vector3d::UnitZ();
    const double d = -n.dot(baseToCamera.translation());
    auto t = calibration::tableFrameFromPlane(Eigen::Vector4d(-n.x(), -n.y(), -n.z(), -d));  // either sign
    QVERIFY2(t, t ? "" : t.error().c_str());
    QVERIFY(std::abs(t->cameraHeightM - 0.80) < 1e-9);  // the camera is 0.8 m above the table
    const Eigen::Vector3d camera = t->cameraToBase.translation();
    QVERIFY(std::abs(camera.x()) < 1e-9 && std::abs(camera.y() - calibration::kTableFrameCameraY) < 1e-9);
    QVERIFY(std::abs(camera.z() - 0.80) < 1e-9);
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.45, 0.24, 0), Eigen::Vector3d(1.0, -0.3, 0)}) {
      const Eigen::Vector3d inGuess = t->cameraToBase * (baseToCamera * p);
      QVERIFY(std::abs(inGuess.z()) < 1e-9);
    }
    const Eigen::Vector3d ahead = t->cameraToBase * (baseToCamera * Eigen::Vector3d(0.45, 0.24, 0));
    QVERIFY(ahead.x() > 0.5 && ahead.x() < 1.0);  // the table point the camera looks at lies ahead, along x
    QVERIFY(std::abs(ahead.y() - calibration::kTableFrameCameraY) < 0.1);
    const nlohmann::json j = calibration::tableFrameJson(*t, "cell");
    QCOMPARE(j["guess"].get<bool>(), true);
    QVERIFY(j["note"].get<std::string>().find("a guess") != std::string::npos);
    QVERIFY(!calibration::tableFrameFromPlane(Eigen::Vector4d(0, 0, 1, 0.001)));  // the camera in the plane
  }

  void a_rebased_source_moves_every_frame_into_the_calibrated_base() {
    Frame f;
    f.source = "memory";
    f.bgr = cv::Mat(4, 4, CV_8UC3, cv::Scalar(0, 0, 0));
    f.xyz = cv::Mat(4, 4, CV_32FC3, cv::Scalar(0, 0, 1));
    Eigen::Isometry3d first = Eigen::Isometry3d::Identity();
    first.translation() = Eigen::Vector3d(1, 2, 3);
    f.cameraToBase = first;
    class One : public sensors::FrameSource {
     public:
      explicit One(Frame f) : f_(std::move(f)) {}
      std::string describe() const override { return "one"; }
      int frameCount() const override { return 1; }
      double frameRateHz() const override { return 0; }
      Result<Frame> frame(int) override { return f_; }
      Frame f_;
    };
    auto source = std::make_shared<One>(f);
    Eigen::Isometry3d calibrated(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
    calibrated.translation() = Eigen::Vector3d(0.5, 0, 0.8);
    auto rebased = calibration::rebaseSource(source, first, calibrated, "calibrated");
    auto got = rebased->frame(0);
    QVERIFY(got);
    QVERIFY((got->cameraToBase.matrix() - calibrated.matrix()).norm() < 1e-12);
    QVERIFY(rebased->describe().find("calibrated") != std::string::npos);
    // Rebasing a rebased source again replaces the correction: no stack of corrections.
    Eigen::Isometry3d again = Eigen::Isometry3d::Identity();
    again.translation() = Eigen::Vector3d(0, 0, 2);
    auto twice = calibration::rebaseSource(rebased, calibrated, again, "again");
    QCOMPARE(dynamic_cast<calibration::RebasedSource*>(twice.get())->inner().get(), source.get());
    QVERIFY((twice->frame(0)->cameraToBase.matrix() - again.matrix()).norm() < 1e-12);
  }
};

GW_TEST_GUILESS_MAIN(BoardCalibrationTest)

}  // namespace board_calibration_test

#include "board_calibration_test.moc"
