// KITTI raw calibration (calib_cam_to_cam.txt + calib_velo_to_cam.txt) beside the object
// benchmark's calib.txt: the bundled raw files, made from the shared frame's calib.txt values in
// the raw layout, give exactly the same projection, and missing files and keys are named.
#include "sensors/lidar_input.h"
#include "support/test_files.h"
#include "support/test_main.h"

#include <QtTest>

#include <filesystem>
#include <fstream>

namespace kitti_raw_calib_test {

namespace {

const std::string kRaw = std::string(GW_SOURCE_DIR) + "/resources/samples/kitti_raw";

}  // namespace

class KittiRawCalibTest : public QObject {
  Q_OBJECT

 private slots:
  void raw_calibration_projects_like_the_object_calib_txt_data() {
    QTest::addColumn<QString>("path");
    QTest::newRow("the folder") << QString::fromStdString(kRaw);
    QTest::newRow("calib_cam_to_cam.txt") << QString::fromStdString(kRaw + "/calib_cam_to_cam.txt");
  }
  void raw_calibration_projects_like_the_object_calib_txt() {
    QFETCH(QString, path);
    auto raw = gw::sensors::loadKittiCalib(path.toStdString());
    QVERIFY2(raw, raw ? "" : raw.error().c_str());
    auto object = gw::sensors::loadKittiCalib(gw::test::dataPath("kitti/000008/calib.txt"));
    QVERIFY(object);
    QCOMPARE(raw->K.fx, object->K.fx);
    QCOMPARE(raw->K.cx, object->K.cx);
    QCOMPARE(raw->K.cy, object->K.cy);
    QCOMPARE(raw->K.width, 1242);
    QCOMPARE(raw->K.height, 375);
    QVERIFY((raw->lidarToCamera.matrix() - object->lidarToCamera.matrix()).norm() < 1e-12);
    QVERIFY(QString::fromStdString(raw->source).contains("calib_velo_to_cam.txt"));
  }

  void the_raw_calibration_registers_the_shared_scan() {
    auto calib = gw::sensors::loadKittiCalib(kRaw);
    QVERIFY(calib);
    auto frame = gw::sensors::loadLidarCamera(gw::test::dataPath("kitti/000008/image_2.png"),
                                     gw::test::dataPath("kitti/000008/velodyne.bin"), *calib);
    QVERIFY2(frame, frame ? "" : frame.error().c_str());
    QVERIFY(frame->lidarCamera.size() > 17000);
  }

  void missing_files_and_keys_are_named_data() {
    QTest::addColumn<QString>("drop");       // the file left out, or the key removed
    QTest::addColumn<QString>("expected");
    QTest::newRow("no calib_velo_to_cam.txt") << "calib_velo_to_cam.txt" << "calib_velo_to_cam.txt";
    QTest::newRow("no P_rect_02") << "P_rect_02" << "calib_cam_to_cam.txt: missing key 'P_rect_02'";
    QTest::newRow("no S_rect_02") << "S_rect_02" << "calib_cam_to_cam.txt: missing key 'S_rect_02'";
    QTest::newRow("no T") << "T" << "calib_velo_to_cam.txt: missing key 'T'";
  }
  void missing_files_and_keys_are_named() {
    QFETCH(QString, drop);
    QFETCH(QString, expected);
    const std::string dir = gw::test::tmpPath("raw_" + std::to_string(std::hash<std::string>()(drop.toStdString())));
    std::filesystem::create_directories(dir);
    for (const char* name : {"calib_cam_to_cam.txt", "calib_velo_to_cam.txt"}) {
      std::filesystem::remove(dir + "/" + name);
      if (drop == name) continue;
      std::ifstream in(kRaw + "/" + name);
      std::ofstream out(dir + "/" + name);
      for (std::string line; std::getline(in, line);)
        if (line.rfind(drop.toStdString() + ":", 0) != 0) out << line << "\n";
    }
    auto calib = gw::sensors::loadKittiCalib(dir);
    QVERIFY(!calib);
    QVERIFY2(QString::fromStdString(calib.error()).contains(expected), calib.error().c_str());
  }
};

GW_TEST_APPLESS_MAIN(KittiRawCalibTest)

}  // namespace kitti_raw_calib_test

#include "kitti_raw_calib_test.moc"
