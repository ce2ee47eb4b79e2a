// LiDAR input: the KITTI scan and calibration (P2's 4th column folded into the transform), PCD and
// PLY scans through PCL, and the LiDAR + camera frame source with KITTI or explicit calibration.
#include "sensors/frame_source.h"
#include "sensors/lidar_input.h"
#include "support/test_files.h"
#include "support/test_main.h"

#include <QtTest>

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <random>

namespace lidar_input_test {

using namespace gw;

namespace {

const std::string kKitti = "kitti/000008/";

}  // namespace

class LidarInputTest : public QObject {
  Q_OBJECT

 private slots:
  void kitti_bin_holds_every_point_in_file_order() {
    const std::string path = test::dataPath(kKitti + "velodyne.bin");
    auto scan = sensors::loadKittiBin(path);
    QVERIFY2(scan.ok(), scan.error().c_str());
    QCOMPARE(scan->points.size(), size_t(17238));
    QCOMPARE(scan->intensity.size(), size_t(17238));
    std::ifstream in(path, std::ios::binary);
    in.seekg(16 * 1000);
    float rec[4];
    in.read(reinterpret_cast<char*>(rec), sizeof rec);
    QCOMPARE(scan->points[1000], Eigen::Vector3f(rec[0], rec[1], rec[2]));
    QCOMPARE(scan->intensity[1000], rec[3]);
  }

  void kitti_calibration_reproduces_P2_R0_Tr_exactly() {
    auto calib = sensors::loadKittiCalib(test::dataPath(kKitti + "calib.txt"));
    QVERIFY2(calib.ok(), calib.error().c_str());
    QCOMPARE(calib->K.fx, 721.5377);
    QCOMPARE(calib->K.fy, 721.5377);
    QCOMPARE(calib->K.cx, 609.5593);
    QCOMPARE(calib->K.cy, 172.854);
    // P2 * R0_rect * Tr_velo_to_cam from the numbers as printed in calib.txt.
    Eigen::Matrix<double, 3, 4> P2;
    P2 << 721.5377, 0, 609.5593, 44.85728, 0, 721.5377, 172.854, 0.2163791, 0, 0, 1, 0.002745884;
    Eigen::Matrix4d R0 = Eigen::Matrix4d::Identity(), Tr = Eigen::Matrix4d::Identity();
    R0.topLeftCorner<3, 3>() << 0.9999238848686, 0.009837759658694, -0.007445048075169,
        -0.009869795292616, 0.9999421238899, -0.004278459120542, 0.007402527146041,
        0.004351614043117, 0.9999631047249;
    Tr.topRows<3>() << 0.007533744908869, -0.9999713897705, -0.0006166020175442, -0.004069766029716,
        0.01480249036103, 0.0007280732970685, -0.9998902082443, -0.076316177845, 0.999862074852,
        0.007523790001869, 0.01480755023658, -0.2717806100845;
    const Eigen::Matrix<double, 3, 4> P = P2 * R0 * Tr;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> fwd(2, 60), side(-20, 20), up(-2, 3);
    for (int i = 0; i < 1000; ++i) {
      const Eigen::Vector3d X(fwd(rng), side(rng), up(rng));
      const Eigen::Vector3d h = P * X.homogeneous();
      const Eigen::Vector3d c = calib->lidarToCamera * X;
      QVERIFY(std::abs(c.z() - h.z()) < 1e-12 * std::max(1.0, std::abs(h.z())) + 1e-12);
      QVERIFY(std::abs(calib->K.fx * c.x() / c.z() + calib->K.cx - h.x() / h.z()) < 1e-9);
      QVERIFY(std::abs(calib->K.fy * c.y() / c.z() + calib->K.cy - h.y() / h.z()) < 1e-9);
    }
  }

  void pcd_and_ply_scans_round_trip_through_pcl_data() {
    QTest::addColumn<QString>("name");
    QTest::newRow("pcd_ascii") << "scan_ascii.pcd";
    QTest::newRow("pcd_binary") << "scan_binary.pcd";
    QTest::newRow("ply_binary") << "scan.ply";
  }
  void pcd_and_ply_scans_round_trip_through_pcl() {
    QFETCH(QString, name);
    auto kitti = sensors::loadKittiBin(test::dataPath(kKitti + "velodyne.bin"));
    QVERIFY2(kitti.ok(), kitti.error().c_str());
    pcl::PointCloud<pcl::PointXYZ> cloud;
    for (const auto& p : kitti->points) cloud.push_back({p.x(), p.y(), p.z()});
    const std::string path = test::tmpPath(name.toStdString());
    if (name == "scan_ascii.pcd")
      QCOMPARE(pcl::io::savePCDFileASCII(path, cloud), 0);
    else if (name == "scan_binary.pcd")
      QCOMPARE(pcl::io::savePCDFileBinary(path, cloud), 0);
    else
      QCOMPARE(pcl::io::savePLYFileBinary(path, cloud), 0);
    auto scan = sensors::loadLidarScan(path);
    QVERIFY2(scan.ok(), scan.error().c_str());
    QCOMPARE(scan->points.size(), kitti->points.size());
    const float tol = name == "scan_ascii.pcd" ? 1e-4f : 0.0f;  // ASCII keeps 8 digits
    for (size_t i = 0; i < scan->points.size(); i += 97)
      QVERIFY((scan->points[i] - kitti->points[i]).norm() <= tol);
  }

  void explicit_calibration_registers_like_the_kitti_file() {
    auto calib = sensors::loadKittiCalib(test::dataPath(kKitti + "calib.txt"));
    QVERIFY2(calib.ok(), calib.error().c_str());
    auto manual = sensors::makeLidarCalibration(calib->K, calib->lidarToCamera, "hand-entered");
    QVERIFY2(manual.ok(), manual.error().c_str());
    const Eigen::Isometry3d toBase(Eigen::Translation3d(0, 0, 1.65));
    sensors::LidarCameraSource kittiSource(test::dataPath(kKitti + "image_2.png"),
                                  test::dataPath(kKitti + "velodyne.bin"), *calib, toBase);
    sensors::LidarCameraSource manualSource(test::dataPath(kKitti + "image_2.png"),
                                   test::dataPath(kKitti + "velodyne.bin"), *manual);
    QCOMPARE(kittiSource.frameCount(), 1);
    auto a = kittiSource.frame(0);
    auto b = manualSource.frame(0);
    QVERIFY2(a.ok(), a.error().c_str());
    QVERIFY2(b.ok(), b.error().c_str());
    QVERIFY(a->fromLidar());
    QCOMPARE(a->K.width, 1242);
    QCOMPARE(a->K.height, 375);
    QCOMPARE(cv::countNonZero(a->lidarIndex != b->lidarIndex), 0);
    QVERIFY(a->cameraToBase.isApprox(toBase));
    int filled = cv::countNonZero(a->lidarIndex >= 0);
    qInfo("KITTI frame: %d of %d pixels carry a LiDAR point", filled, 1242 * 375);
    QVERIFY(filled > 10000);
  }

  void a_calibration_that_misses_the_image_is_an_error() {
    auto calib = sensors::loadKittiCalib(test::dataPath(kKitti + "calib.txt"));
    QVERIFY2(calib.ok(), calib.error().c_str());
    calib->lidarToCamera.pretranslate(Eigen::Vector3d(0, 0, -500));  // everything behind
    const std::string bin = test::dataPath(kKitti + "velodyne.bin");
    auto frame = sensors::loadLidarCamera(test::dataPath(kKitti + "image_2.png"), bin, *calib);
    QVERIFY(!frame.ok());
    QVERIFY2(frame.error().find(bin + ": no LiDAR point lands in") == 0, frame.error().c_str());
  }

  void explicit_matrix_must_be_finite_affine() {
    Intrinsics K;
    K.fx = K.fy = 500;
    Eigen::Affine3d T = Eigen::Affine3d::Identity();
    T(0, 3) = std::nan("");
    auto calib = sensors::makeLidarCalibration(K, T, "scene.json");
    QVERIFY(!calib.ok());
    QVERIFY2(calib.error() == "scene.json: LiDAR-to-camera matrix holds a non-finite value",
             calib.error().c_str());
  }
};

GW_TEST_APPLESS_MAIN(LidarInputTest)

}  // namespace lidar_input_test

#include "lidar_input_test.moc"
