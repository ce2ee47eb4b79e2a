// RGB-D pairs: TUM (scale 5000) and Redwood (scale 1000) depth in metres, float depth images,
// intrinsics from "fx,fy,cx,cy" text and Open3D JSON, and the single-pair frame source.
#include "sensors/frame_source.h"
#include "sensors/intrinsics_io.h"
#include "sensors/rgbd_input.h"
#include "support/test_files.h"
#include "support/test_main.h"
#include "support/under_ci.h"

#include <QtTest>

#include <opencv2/imgcodecs.hpp>

#include <cmath>

namespace rgbd_input_test {

using namespace gw;

namespace {

Intrinsics kinect() {
  Intrinsics K;
  K.fx = K.fy = 525, K.cx = 319.5, K.cy = 239.5;
  return K;
}

}  // namespace

class RgbdInputTest : public QObject {
  Q_OBJECT

 private slots:
  void depth_is_raw_over_scale_in_metres_data() {
    QTest::addColumn<QString>("rgb");
    QTest::addColumn<QString>("depth");
    QTest::addColumn<double>("scale");
    QTest::newRow("tum_5000") << "tum/TUM_color.png"
                              << "tum/TUM_depth.png" << 5000.0;
    QTest::newRow("redwood_1000") << "redwood_livingroom/color/00002.jpg"
                                  << "redwood_livingroom/depth/00002.png" << 1000.0;
  }
  void depth_is_raw_over_scale_in_metres() {
    QFETCH(QString, rgb);
    QFETCH(QString, depth);
    QFETCH(double, scale);
    const std::string depthPath = test::dataPath(depth.toStdString());
    auto frame = sensors::loadRgbd(test::dataPath(rgb.toStdString()), depthPath, scale, kinect());
    QVERIFY2(frame.ok(), frame.error().c_str());
    QCOMPARE(frame->K.width, 640);
    QCOMPARE(frame->K.height, 480);
    QCOMPARE(frame->bgr.type(), CV_8UC3);
    const cv::Mat raw = cv::imread(depthPath, cv::IMREAD_ANYDEPTH);
    double sumZ = 0;
    int n = 0;
    for (int v = 0; v < raw.rows; v += 3)
      for (int u = 0; u < raw.cols; u += 3) {
        const int d = raw.at<std::uint16_t>(v, u);
        QCOMPARE(frame->hasPoint(u, v), d != 0);
        if (d == 0) continue;
        QVERIFY(std::abs(frame->pointCamera(u, v).z() - d / scale) < 1e-6);
        sumZ += d / scale, ++n;
      }
    qInfo("%s: mean depth %.3f m over %d sampled pixels", qPrintable(depth), sumZ / n, n);
    QVERIFY(sumZ / n > 0.3 && sumZ / n < 8);  // indoor scenes, metres
  }

  void float_depth_images_are_metres_already() {
    if (!cv::haveImageWriter("x.tiff")) GW_SKIP_OR_FAIL_UNDER_CI("this OpenCV cannot write TIFF (built without libtiff)");
    cv::Mat depth(48, 64, CV_32F, cv::Scalar(1.25f));
    depth.at<float>(0, 0) = std::nanf("");
    depth.at<float>(0, 1) = -2.0f;
    const std::string depthPath = test::tmpPath("float_depth.tiff");
    const std::string rgbPath = test::tmpPath("float_rgb.png");
    QVERIFY(cv::imwrite(depthPath, depth));
    QVERIFY(cv::imwrite(rgbPath, cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3))));
    Intrinsics K = kinect();
    K.cx = 31.5, K.cy = 23.5;
    auto frame = sensors::loadRgbd(rgbPath, depthPath, 1000, K);  // the scale does not apply to metres
    QVERIFY2(frame.ok(), frame.error().c_str());
    QVERIFY(!frame->hasPoint(0, 0));
    QVERIFY(!frame->hasPoint(1, 0));
    QCOMPARE(frame->pointCamera(10, 10).z(), 1.25);
  }

  void intrinsics_text_is_parsed_or_refused_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<bool>("ok");
    QTest::addColumn<QString>("problem");
    QTest::newRow("plain") << "525,525,319.5,239.5" << true << "";
    QTest::newRow("with_spaces") << " 525, 525 , 319.5,239.5 " << true << "";
    QTest::newRow("three_numbers") << "525,525,319.5" << false << "expected 4 numbers";
    QTest::newRow("five_numbers") << "525,525,319.5,239.5,1" << false << "expected 4 numbers";
    QTest::newRow("word") << "525,abc,319.5,239.5" << false << "'abc' is not a number";
    QTest::newRow("nan") << "nan,525,319.5,239.5" << false << "finite";
    QTest::newRow("negative_focal") << "-525,525,319.5,239.5" << false << "positive";
    QTest::newRow("empty") << "" << false << "expected 4 numbers";
  }
  void intrinsics_text_is_parsed_or_refused() {
    QFETCH(QString, text);
    QFETCH(bool, ok);
    QFETCH(QString, problem);
    auto K = sensors::parseIntrinsics(text.toStdString());
    QCOMPARE(K.ok(), ok);
    if (ok) {
      QCOMPARE(K->fx, 525.0);
      QCOMPARE(K->cy, 239.5);
    } else {
      QVERIFY2(QString::fromStdString(K.error()).contains(problem), K.error().c_str());
    }
  }

  void open3d_intrinsics_json_is_column_major() {
    auto K = sensors::loadIntrinsicsJson(test::dataPath("redwood_livingroom/camera_primesense.json"));
    QVERIFY2(K.ok(), K.error().c_str());
    QCOMPARE(K->fx, 525.0);
    QCOMPARE(K->fy, 525.0);
    QCOMPARE(K->cx, 319.5);
    QCOMPARE(K->cy, 239.5);
    QCOMPARE(K->width, 640);
    QCOMPARE(K->height, 480);
  }

  void intrinsics_for_another_image_size_are_refused() {
    Intrinsics K = kinect();
    K.width = 320, K.height = 240;
    const std::string rgb = test::dataPath("tum/TUM_color.png");
    auto frame = sensors::loadRgbd(rgb, test::dataPath("tum/TUM_depth.png"), 5000, K);
    QVERIFY(!frame.ok());
    QVERIFY2(QString::fromStdString(frame.error()).contains("intrinsics are for 320x240"),
             frame.error().c_str());
    QVERIFY(QString::fromStdString(frame.error()).contains(QString::fromStdString(rgb)));
  }

  void single_pair_source_has_one_frame_with_its_transform() {
    const Eigen::Isometry3d T(Eigen::Translation3d(0.5, 0, 1));
    sensors::RgbdSource source({{test::dataPath("tum/TUM_color.png"), test::dataPath("tum/TUM_depth.png")}},
                      5000, kinect(), {T});
    QCOMPARE(source.frameCount(), 1);
    QCOMPARE(source.frameRateHz(), 0.0);
    QVERIFY(source.describe().find("TUM_color.png") != std::string::npos);
    auto frame = source.frame(0);
    QVERIFY2(frame.ok(), frame.error().c_str());
    QVERIFY(frame->cameraToBase.isApprox(T));
    auto beyond = source.frame(1);
    QVERIFY(!beyond.ok());
    QVERIFY2(beyond.error().find("frame 1 does not exist") != std::string::npos,
             beyond.error().c_str());
  }
};

GW_TEST_APPLESS_MAIN(RgbdInputTest)

}  // namespace rgbd_input_test

#include "rgbd_input_test.moc"
