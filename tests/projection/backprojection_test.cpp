// Depth back-projection and the pixel -> 3D lookups: the TUM pair round trip (back-project, then
// project lands on the same pixel), metric depth values, and lookups in the base frame.
#include "projection/lookup.h"
#include "projection/projection.h"
#include "sensors/rgbd_input.h"
#include "support/test_main.h"

#include <QtTest>

#include <opencv2/imgcodecs.hpp>

#include <cmath>

namespace backprojection_test {

using namespace gw;

namespace {

const std::string kTum = std::string(GW_DATA_DIR) + "/tum/";

Intrinsics tumCamera() {
  Intrinsics K;
  K.fx = K.fy = 525.0, K.cx = 319.5, K.cy = 239.5;
  return K;
}

}  // namespace

class BackprojectionTest : public QObject {
  Q_OBJECT

 private slots:
  void tum_pair_round_trips_to_the_same_pixel() {
    auto frame = sensors::loadRgbd(kTum + "TUM_color.png", kTum + "TUM_depth.png", 5000, tumCamera());
    QVERIFY2(frame.ok(), frame.error().c_str());
    const cv::Mat raw = cv::imread(kTum + "TUM_depth.png", cv::IMREAD_ANYDEPTH);
    QCOMPARE(raw.type(), CV_16UC1);
    int valid = 0;
    double worst = 0;
    for (int v = 0; v < raw.rows; ++v) {
      for (int u = 0; u < raw.cols; ++u) {
        const int d = raw.at<std::uint16_t>(v, u);
        QCOMPARE(frame->hasPoint(u, v), d != 0);
        if (d == 0) continue;
        ++valid;
        const Eigen::Vector3d p = frame->pointCamera(u, v);
        QVERIFY(std::abs(p.z() - d / 5000.0) < 1e-6);
        const Eigen::Vector2d px = frame->K.project(p);
        worst = std::max({worst, std::abs(px.x() - u), std::abs(px.y() - v)});
      }
    }
    qInfo("TUM: %d pixels with depth, worst round-trip error %.3g px", valid, worst);
    QVERIFY(valid > 100000);
    QVERIFY(worst < 1e-3);
    QCOMPARE(projection::validPointCount(*frame), valid);
  }

  void projection_of_back_projected_points_fills_the_same_pixels() {
    auto frame = sensors::loadRgbd(kTum + "TUM_color.png", kTum + "TUM_depth.png", 5000, tumCamera());
    QVERIFY2(frame.ok(), frame.error().c_str());
    std::vector<Eigen::Vector3f> points;
    for (int v = 0; v < frame->height(); v += 7)
      for (int u = 0; u < frame->width(); u += 7)
        if (frame->hasPoint(u, v)) points.push_back(frame->pointCamera(u, v).cast<float>());
    const auto projected = projection::projectPoints(points, Eigen::Affine3d::Identity(), frame->K);
    QCOMPARE(projected.size(), points.size());
    for (const auto& p : projected) {
      QCOMPARE(int(std::lround(p.u)) % 7, 0);
      QCOMPARE(int(std::lround(p.v)) % 7, 0);
    }
  }

  void lookups_answer_in_camera_and_base_frames() {
    Frame frame;
    frame.K = tumCamera();
    frame.K.width = 640, frame.K.height = 480;
    cv::Mat depth(480, 640, CV_32F, cv::Scalar(std::nanf("")));
    depth.at<float>(100, 200) = 2.0f;
    frame.xyz = projection::backProjectDepth(depth, frame.K);
    frame.bgr = cv::Mat(480, 640, CV_8UC3);
    frame.cameraToBase =
        Eigen::Translation3d(1, 2, 3) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ());

    const auto cam = projection::pointInCamera(frame, 200, 100);
    QVERIFY(cam.has_value());
    QVERIFY((*cam - Eigen::Vector3d((200 - 319.5) * 2 / 525, (100 - 239.5) * 2 / 525, 2)).norm() <
            1e-6);
    const auto base = projection::pointInBase(frame, 200, 100);
    QVERIFY(base.has_value());
    QVERIFY((*base - Eigen::Vector3d(1 - cam->y(), 2 + cam->x(), 3 + cam->z())).norm() < 1e-9);

    QVERIFY(!projection::pointInCamera(frame, 201, 100).has_value());  // no depth there
    QVERIFY(!projection::pointInBase(frame, -1, 100).has_value());     // outside the image
    QVERIFY(!projection::pointInCamera(frame, 640, 0).has_value());

    const auto near = projection::nearestPoint(frame, 203.2, 101.0, 5);
    QVERIFY(near.has_value());
    QCOMPARE(near->u, 200);
    QCOMPARE(near->v, 100);
    QVERIFY((near->base - *base).norm() < 1e-12);
    QVERIFY(!projection::nearestPoint(frame, 210, 100, 5).has_value());  // 10 px away: outside the radius
  }

  void depth_without_reading_stays_empty_data() {
    QTest::addColumn<float>("depth");
    QTest::addColumn<bool>("valid");
    QTest::newRow("positive") << 1.5f << true;
    QTest::newRow("zero") << 0.0f << false;
    QTest::newRow("negative") << -1.0f << false;
    QTest::newRow("nan") << std::nanf("") << false;
    QTest::newRow("infinite") << std::numeric_limits<float>::infinity() << false;
  }
  void depth_without_reading_stays_empty() {
    QFETCH(float, depth);
    QFETCH(bool, valid);
    Intrinsics K = tumCamera();
    const cv::Mat xyz = projection::backProjectDepth(cv::Mat(2, 2, CV_32F, cv::Scalar(depth)), K);
    QCOMPARE(xyz.type(), CV_32FC3);
    const cv::Vec3f p = xyz.at<cv::Vec3f>(1, 1);
    QCOMPARE(std::isfinite(p[2]), valid);
  }
};

GW_TEST_APPLESS_MAIN(BackprojectionTest)

}  // namespace backprojection_test

#include "backprojection_test.moc"
