// `groundwork calibrate` end to end, as docs/cli.md runs it: a work cell with a ChArUco board on
// its table (worldgen --board), calibrated from its image to within 3 mm and 0.3 degrees of the
// cell's true camera pose, the file fed to perceive (--camera-to-base and a scene file's
// camera_to_base_file); hand-eye views from a wrist camera (worldgen --hand-eye-views) giving the
// true camera_to_gripper; the table-frame guess marked as one wherever it shows; refusals with
// their reason and exit code.
#include "support/groundwork_process.h"

#include "core/files.h"
#include "core/json_geometry.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace calibrate_cli_test {

using namespace gw;
using gw::test::groundwork;
using gw::test::tmpPath;

namespace {

constexpr const char* kBoard = "charuco:7x5:0.04:0.03:DICT_5X5_100";

nlohmann::json readJson(const QString& path) {
  std::ifstream in(path.toStdString());
  std::stringstream s;
  s << in.rdbuf();
  return nlohmann::json::parse(s.str());
}

Eigen::Isometry3d transformAt(const nlohmann::json& j, const char* key) {
  auto T = transformFromJson(j.at(key), key);
  if (!T) qFatal("%s", T.error().c_str());
  return *T;
}

double mmBetween(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm() * 1000;
}
double degBetween(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const Eigen::Matrix3d R = a.linear().transpose() * b.linear();
  return std::acos(std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0)) * 180.0 / 3.14159265358979323846;
}

QString describe(const gw::test::Run& r) { return r.out + r.err; }

}  // namespace

class CalibrateCliTest : public QObject {
  Q_OBJECT

  QString cell_;

 private slots:
  void initTestCase() {
    cell_ = tmpPath("board-cell");
    std::filesystem::remove_all(cell_.toStdString());
    const auto r = groundwork({"worldgen", "--task", "1", "--seed", "4", "--board", kBoard, "--out", cell_});
    QVERIFY2(r.exitCode == 0, qPrintable(describe(r)));
    for (const char* f : {"board.png", "intrinsics.json", "board_to_base.json", "board_truth.json", "scene.json"})
      QVERIFY2(QFile::exists(cell_ + "/" + f), f);
  }

  void a_board_on_the_table_calibrates_the_camera_within_3_mm_and_0_3_degrees() {
    const QString out = cell_ + "/calibration.json";
    const auto r = groundwork({"calibrate", "--image", cell_ + "/board.png", "--intrinsics", cell_ + "/intrinsics.json",
                               "--board", kBoard, "--board-in-base", cell_ + "/board_to_base.json", "--overlay",
                               cell_ + "/corners.png", "--out", out});
    QVERIFY2(r.exitCode == 0, qPrintable(describe(r)));
    QVERIFY2(r.out.contains("reprojection error"), qPrintable(r.out));
    const nlohmann::json c = readJson(out), truth = readJson(cell_ + "/board_truth.json");
    const double mm = mmBetween(transformAt(c, "camera_to_base"), transformAt(truth, "camera_to_base"));
    const double deg = degBetween(transformAt(c, "camera_to_base"), transformAt(truth, "camera_to_base"));
    qInfo("CLI on a rendered cell: camera_to_base %.3f mm, %.4f deg from the truth; reprojection %.3f px, %zu corners",
          mm, deg, c["reprojection_error_px"].get<double>(), c["corners"].size());
    QVERIFY2(mm < 3.0, qPrintable(QString::number(mm)));
    QVERIFY2(deg < 0.3, qPrintable(QString::number(deg)));
    QVERIFY(c["reprojection_error_px"].get<double>() < 0.5);
    QVERIFY(c["corners"].size() >= 6);
    QCOMPARE(c["guess"].get<bool>(), false);
    QVERIFY(QFile::exists(cell_ + "/corners.png"));
    // The numbers are the same whatever the desktop's locale.
    const auto de = gw::test::groundworkWith({"LC_ALL=de_DE.UTF-8"},
                                             {"calibrate", "--image", cell_ + "/board.png", "--intrinsics",
                                              "525,525,319.5,239.5", "--board", kBoard, "--board-in-base",
                                              cell_ + "/board_to_base.json", "--out", cell_ + "/calibration_de.json"});
    QVERIFY2(de.exitCode == 0, qPrintable(describe(de)));
    QCOMPARE(readJson(cell_ + "/calibration_de.json")["camera_to_base"], c["camera_to_base"]);
  }

  void perceive_takes_the_calibration_from_the_option_and_from_the_scene_file() {
    const QString calibration = cell_ + "/calibration.json";
    QVERIFY(QFile::exists(calibration));
    const nlohmann::json c = readJson(calibration);
    auto r = groundwork({"perceive", "--scene", cell_ + "/scene.json", "--camera-to-base", calibration, "--out",
                         tmpPath("perceived-option")});
    QVERIFY2(r.exitCode == 0, qPrintable(describe(r)));
    QVERIFY((transformAt(readJson(tmpPath("perceived-option") + "/scene.json"), "camera_to_base").matrix() -
             transformAt(c, "camera_to_base").matrix()).norm() < 1e-6);
    // A scene file naming the calibration: camera_to_base_file, relative to the scene file.
    nlohmann::json scene = readJson(cell_ + "/scene.json");
    scene.erase("camera_to_base");
    scene["camera_to_base_file"] = "calibration.json";
    QVERIFY(writeFile((cell_ + "/scene_calibrated.json").toStdString(), scene.dump(2)));
    r = groundwork({"perceive", "--scene", cell_ + "/scene_calibrated.json", "--out", tmpPath("perceived-file")});
    QVERIFY2(r.exitCode == 0, qPrintable(describe(r)));
    QVERIFY((transformAt(readJson(tmpPath("perceived-file") + "/scene.json"), "camera_to_base").matrix() -
             transformAt(c, "camera_to_base").matrix()).norm() < 1e-6);
    // Both keys at once, or a file that is not one, are refused naming the scene and the key.
    scene["camera_to_base"] = nlohmann::json::array({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});
    QVERIFY(writeFile((cell_ + "/scene_both.json").toStdString(), scene.dump(2)));
    r = groundwork({"perceive", "--scene", cell_ + "/scene_both.json", "--out", tmpPath("perceived-both")});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("scene_both.json: 'camera_to_base_file': give camera_to_base or camera_to_base_file"),
             qPrintable(r.err));
    r = groundwork({"perceive", "--scene", cell_ + "/scene.json", "--camera-to-base", cell_ + "/intrinsics.json",
                    "--out", tmpPath("perceived-bad")});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("intrinsics.json: expected {\"camera_to_base\": 4x4"), qPrintable(r.err));
  }

  void an_image_without_the_board_is_refused_naming_the_image() {
    const auto r = groundwork({"calibrate", "--image", cell_ + "/rgb.png", "--intrinsics", cell_ + "/intrinsics.json",
                               "--board", kBoard, "--board-in-base", cell_ + "/board_to_base.json", "--out",
                               tmpPath("none.json")});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("rgb.png: too few ChArUco corners"), qPrintable(r.err));
    QVERIFY(!QFile::exists(tmpPath("none.json")));
  }

  void bad_usage_says_what_is_missing() {
    const std::pair<QStringList, const char*> cases[] = {
        {{"calibrate", "--image", "x.png", "--out", "o.json"}, "--board charuco:COLSxROWS"},
        {{"calibrate", "--image", "x.png", "--board", "charuco:7x5:0.04:0.03:DICT_1X1_1", "--intrinsics", "1,1,1,1",
          "--out", "o.json"},
         "unknown dictionary 'DICT_1X1_1'"},
        {{"calibrate", "--board", kBoard, "--out", "o.json"}, "give exactly one of --image FILE"},
        {{"calibrate", "--image", "x.png", "--board", kBoard, "--intrinsics", "1,1,1,1", "--out", "o.json"},
         "--image needs --board-in-base"},
        {{"calibrate", "--hand-eye", "p.json", "--board", kBoard, "--intrinsics", "1,1,1,1", "--out", "o.json"},
         "--hand-eye needs --images DIR"},
    };
    for (const auto& [args, reason] : cases) {
      const auto r = groundwork(args);
      QCOMPARE(r.exitCode, 2);
      QVERIFY2(r.err.contains(QLatin1String(reason)), qPrintable(r.err));
    }
  }

  void hand_eye_views_from_a_wrist_camera_give_camera_to_gripper() {
    const QString dir = tmpPath("wrist-cell");
    std::filesystem::remove_all(dir.toStdString());
    auto r = groundwork({"worldgen", "--task", "2", "--board", kBoard, "--hand-eye-views", "8", "--out", dir});
    QVERIFY2(r.exitCode == 0, qPrintable(describe(r)));
    const QString out = dir + "/hand-eye.json";
    r = groundwork({"calibrate", "--hand-eye", dir + "/hand_eye/poses.json", "--images", dir + "/hand_eye",
                    "--intrinsics", dir + "/intrinsics.json", "--board", kBoard, "--out", out});
    QVERIFY2(r.exitCode == 0, qPrintable(describe(r)));
    QVERIFY2(r.out.contains("residual"), qPrintable(r.out));
    const nlohmann::json h = readJson(out), truth = readJson(dir + "/hand_eye/truth.json");
    const double mm = mmBetween(transformAt(h, "camera_to_gripper"), transformAt(truth, "camera_to_gripper"));
    const double deg = degBetween(transformAt(h, "camera_to_gripper"), transformAt(truth, "camera_to_gripper"));
    qInfo("CLI hand-eye, %d views: camera_to_gripper %.3f mm, %.4f deg from the truth; residual %.3f mm RMS",
          h["pairs"].get<int>(), mm, deg, h["residual"]["translation_mm_rms"].get<double>());
    QVERIFY2(mm < 3.0 && deg < 0.3, qPrintable(QString::number(mm) + " mm " + QString::number(deg) + " deg"));
    QVERIFY(h["residual"]["translation_mm_rms"].get<double>() < 3.0);
    QCOMPARE(QString::fromStdString(h["mode"].get<std::string>()), QStringLiteral("eye-in-hand"));
  }

  void the_table_frame_is_a_guess_and_says_so() {
    const QString out = tmpPath("table-frame.json");
    auto r = groundwork({"calibrate", "--table-frame", cell_ + "/scene.json", "--out", out});
    QVERIFY2(r.exitCode == 0, qPrintable(describe(r)));
    QVERIFY2(r.out.contains("GUESS"), qPrintable(r.out));
    const nlohmann::json t = readJson(out);
    QCOMPARE(t["guess"].get<bool>(), true);
    QVERIFY(t["note"].get<std::string>().find("a guess") != std::string::npos);
    // The cell's camera is 0.8 m above its table.
    QVERIFY2(std::abs(t["camera_height_m"].get<double>() - 0.80) < 0.01, qPrintable(QString::number(t["camera_height_m"].get<double>())));
    r = groundwork({"perceive", "--scene", cell_ + "/scene.json", "--camera-to-base", out, "--out", tmpPath("guessed")});
    QVERIFY2(r.exitCode == 0, qPrintable(describe(r)));
    QVERIFY2(r.out.contains("is a GUESS"), qPrintable(r.out));
  }
};

GW_TEST_GUILESS_MAIN(CalibrateCliTest)

}  // namespace calibrate_cli_test

#include "calibrate_cli_test.moc"
