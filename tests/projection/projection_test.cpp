// LiDAR-to-image projection: the KITTI frame against P2 * R0_rect * Tr_velo_to_cam computed
// independently, the nearest-point z-buffer, and the in-front / inside-image rules.
#include "projection/overlay.h"
#include "projection/projection.h"
#include "sensors/lidar_input.h"
#include "sensors/rgbd_input.h"
#include "support/kitti_reference.h"
#include "support/test_main.h"

#include <QtTest>

#include <cmath>
#include <map>

namespace projection_test {

using namespace gw;

namespace {

const std::string kKitti = std::string(GW_DATA_DIR) + "/kitti/000008/";

Intrinsics smallCamera() {
  Intrinsics K;
  K.fx = 100, K.fy = 100, K.cx = 20, K.cy = 10, K.width = 40, K.height = 20;
  return K;
}

}  // namespace

class ProjectionTest : public QObject {
  Q_OBJECT

 private slots:
  void kitti_projection_equals_P2_R0_Tr_for_every_point() {
    const auto ref = test::loadKittiReference();
    auto calib = sensors::loadKittiCalib(kKitti + "calib.txt");
    QVERIFY2(calib.ok(), calib.error().c_str());
    auto scan = sensors::loadKittiBin(kKitti + "velodyne.bin");
    QVERIFY2(scan.ok(), scan.error().c_str());
    QCOMPARE(scan->points.size(), ref.points.size());
    Intrinsics K = calib->K;
    K.width = 1242, K.height = 375;

    // The reference: every point with w > 0.01 whose rounded pixel is inside the image.
    std::map<int, Eigen::Vector3d> expected;  // index -> (u, v, w)
    for (size_t i = 0; i < ref.points.size(); ++i) {
      const Eigen::Vector3d h = ref.P * ref.points[i].head<3>().cast<double>().homogeneous();
      const double u = h.x() / h.z(), v = h.y() / h.z();
      if (h.z() > 0.01 && std::round(u) >= 0 && std::round(u) < 1242 && std::round(v) >= 0 &&
          std::round(v) < 375)
        expected[int(i)] = {u, v, h.z()};
    }
    const auto projected = projection::projectPoints(scan->points, calib->lidarToCamera, K);
    QCOMPARE(projected.size(), expected.size());
    QVERIFY(projected.size() > 15000);  // the scan is cropped to the camera's field of view
    double worst = 0;
    for (const auto& p : projected) {
      const auto it = expected.find(p.index);
      QVERIFY2(it != expected.end(), qPrintable(QString("point %1 not expected").arg(p.index)));
      worst = std::max({worst, std::abs(p.u - it->second.x()), std::abs(p.v - it->second.y())});
      QVERIFY(std::abs(p.depth - it->second.z()) < 1e-6);
    }
    qInfo("KITTI: %zu of %zu points in the image, worst pixel difference %.3g px", projected.size(),
          ref.points.size(), worst);
    QVERIFY(worst < 1e-3);
  }

  void registered_kitti_frame_keeps_the_nearest_point_per_pixel() {
    auto calib = sensors::loadKittiCalib(kKitti + "calib.txt");
    QVERIFY2(calib.ok(), calib.error().c_str());
    auto frame = sensors::loadLidarCamera(kKitti + "image_2.png", kKitti + "velodyne.bin", *calib);
    QVERIFY2(frame.ok(), frame.error().c_str());
    QCOMPARE(frame->width(), 1242);
    QCOMPARE(frame->lidarCamera.size(), size_t(17238));
    auto scan = sensors::loadKittiBin(kKitti + "velodyne.bin");
    const auto projected = projection::projectPoints(scan->points, calib->lidarToCamera, frame->K);
    int filled = 0;
    for (const auto& p : projected) {
      const int u = int(std::lround(p.u)), v = int(std::lround(p.v));
      const int winner = frame->lidarIndex.at<int>(v, u);
      QVERIFY(winner >= 0);
      QVERIFY(frame->pointCamera(u, v).z() <= p.depth + 1e-5);  // nobody nearer was dropped
      if (winner == p.index) {
        ++filled;
        const Eigen::Vector3f& q = frame->lidarCamera[size_t(p.index)];
        QVERIFY((frame->pointCamera(u, v) - q.cast<double>()).norm() < 1e-9);
      }
    }
    int pixels = 0;
    for (int v = 0; v < frame->height(); ++v)
      for (int u = 0; u < frame->width(); ++u) pixels += frame->lidarIndex.at<int>(v, u) >= 0;
    QCOMPARE(filled, pixels);  // every filled pixel holds one of the projected points
    QVERIFY(pixels < int(projected.size()));  // some pixels are hit by several points
  }

  void nearer_point_wins_a_shared_pixel_in_any_order() {
    for (bool nearFirst : {true, false}) {
      Frame frame;
      frame.K = smallCamera();
      frame.bgr = cv::Mat(20, 40, CV_8UC3, cv::Scalar::all(0));
      std::vector<Eigen::Vector3f> pts{{0.0f, 0.0f, 2.0f}, {0.0f, 0.0f, 1.0f}};
      if (nearFirst) std::swap(pts[0], pts[1]);
      QCOMPARE(projection::registerCameraPoints(frame, pts), 1);
      QCOMPARE(frame.pointCamera(20, 10).z(), 1.0);
      QCOMPARE(frame.lidarIndex.at<int>(10, 20), nearFirst ? 0 : 1);
      QVERIFY(!frame.hasPoint(0, 0));
      QCOMPARE(frame.lidarIndex.at<int>(0, 0), -1);
    }
  }

  void points_behind_or_outside_the_image_are_dropped_data() {
    QTest::addColumn<float>("x");
    QTest::addColumn<float>("y");
    QTest::addColumn<float>("z");
    QTest::addColumn<bool>("kept");
    // smallCamera: u = 100 x / z + 20, v = 100 y / z + 10, image 40 x 20.
    QTest::newRow("on_axis") << 0.0f << 0.0f << 1.0f << true;
    QTest::newRow("behind_camera") << 0.0f << 0.0f << -1.0f << false;
    QTest::newRow("at_the_lens") << 0.0f << 0.0f << 0.005f << false;
    QTest::newRow("left_edge_rounds_to_0") << -0.204f << 0.0f << 1.0f << true;   // u = -0.4
    QTest::newRow("left_of_image") << -0.206f << 0.0f << 1.0f << false;          // u = -0.6
    QTest::newRow("right_edge_rounds_to_39") << 0.194f << 0.0f << 1.0f << true;  // u = 39.4
    QTest::newRow("right_of_image") << 0.196f << 0.0f << 1.0f << false;          // u = 39.6
    QTest::newRow("below_image") << 0.0f << 0.1f << 1.0f << false;               // v = 20
    QTest::newRow("not_finite") << std::nanf("") << 0.0f << 1.0f << false;
  }
  void points_behind_or_outside_the_image_are_dropped() {
    QFETCH(float, x);
    QFETCH(float, y);
    QFETCH(float, z);
    QFETCH(bool, kept);
    const auto out = projection::projectPoints({{x, y, z}}, Eigen::Affine3d::Identity(), smallCamera());
    QCOMPARE(out.size(), size_t(kept ? 1 : 0));
    Frame frame;
    frame.K = smallCamera();
    frame.bgr = cv::Mat(20, 40, CV_8UC3);
    QCOMPARE(projection::registerCameraPoints(frame, {{x, y, z}}), kept ? 1 : 0);
  }

  void csv_lists_index_u_v_depth_with_fixed_decimals() {
    const std::string csv = projection::projectedPointsCsv({{7, 1.23456, 2.5, 3.14159}, {12, 0, 0, 10}});
    QCOMPARE(QString::fromStdString(csv),
             QString("index,u,v,depth\n7,1.235,2.500,3.1416\n12,0.000,0.000,10.0000\n"));
  }

  void overlay_colours_points_by_depth_over_the_image() {
    const cv::Mat grey(20, 40, CV_8UC3, cv::Scalar::all(128));
    const cv::Mat out = projection::drawDepthOverlay(grey, {{0, 5, 5, 1.0}, {1, 30, 12, 9.0}}, 2);
    QCOMPARE(out.size(), grey.size());
    const cv::Vec3b nearColour = out.at<cv::Vec3b>(5, 5), farColour = out.at<cv::Vec3b>(12, 30);
    QVERIFY(nearColour != cv::Vec3b(128, 128, 128));
    QVERIFY(farColour != nearColour);
    QVERIFY(nearColour[0] > nearColour[2]);                        // turbo: near is blue
    QVERIFY(farColour[2] > farColour[0]);                          // far is red
    QCOMPARE(out.at<cv::Vec3b>(18, 2), cv::Vec3b(128, 128, 128));  // untouched elsewhere
  }
};

GW_TEST_APPLESS_MAIN(ProjectionTest)

}  // namespace projection_test

#include "projection_test.moc"
