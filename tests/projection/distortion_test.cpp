// Lens distortion: pixels distorted and undistorted through OpenCV round-trip on calibrations with
// strong distortion, raw images are undistorted the right way round, ROS camera_info YAML (the
// layout camera_calibration writes) is read with its model, and bad YAML names the file and key.
#include "projection/distortion.h"
#include "sensors/intrinsics_io.h"
#include "support/scratch.h"
#include "support/test_main.h"
#include "transport/ros_messages.h"

#include <QtTest>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace distortion_test {

namespace {

using gw::DistortionModel;
using gw::Intrinsics;

Intrinsics camera(DistortionModel model, std::vector<double> d) {
  Intrinsics K;
  K.fx = 520, K.fy = 515, K.cx = 321.5, K.cy = 243.2, K.width = 640, K.height = 480;
  K.distortionModel = model;
  K.distortion = std::move(d);
  return K;
}

// A wide-angle plumb_bob fit (about 20 % barrel at the corners) and a rational_polynomial fit of
// the kind camera_calibration gives for a fisheye-like lens.
Intrinsics strongPlumbBob() { return camera(DistortionModel::PlumbBob, {-0.42, 0.21, 0.0012, -0.0016, -0.06}); }
Intrinsics strongRational() {
  return camera(DistortionModel::RationalPolynomial, {2.1, 0.9, 0.0008, -0.0011, 0.02, 2.45, 1.55, 0.18});
}

std::string scratchFile(const std::string& name, const std::string& text) {
  const std::string dir = gw::test::scratchRoot() + "/distortion";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// ost.yaml as ROS camera_calibration writes it (cameracalibrator.py, monocular), with the
// published TUM Freiburg 1 RGB calibration.
const char* kOstYaml = R"(image_width: 640
image_height: 480
camera_name: narrow_stereo
camera_matrix:
  rows: 3
  cols: 3
  data: [517.3, 0, 318.6, 0, 516.5, 255.3, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0.2624, -0.9531, -0.0054, 0.0026, 1.1633]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [514.9, 0, 319.0, 0, 0, 515.4, 254.6, 0, 0, 0, 1, 0]
)";

}  // namespace

class DistortionTest : public QObject {
  Q_OBJECT

 private slots:
  void raw_pixels_round_trip_within_a_hundredth_of_a_pixel_data() {
    QTest::addColumn<int>("which");
    QTest::newRow("plumb_bob, strong barrel") << 0;
    QTest::newRow("rational_polynomial, fisheye-like") << 1;
  }
  void raw_pixels_round_trip_within_a_hundredth_of_a_pixel() {
    QFETCH(int, which);
    const Intrinsics K = which == 0 ? strongPlumbBob() : strongRational();
    QVERIFY(K.distorted());
    double worst = 0, largestShift = 0;
    for (int v = 0; v < K.height; v += 16)
      for (int u = 0; u < K.width; u += 16) {
        // back-project the raw pixel at 1.7 m, then project the point again through the lens
        const Eigen::Vector3d p = gw::projection::backProjectDistorted(K, u, v, 1.7);
        QCOMPARE(p.z(), 1.7);
        const Eigen::Vector2d again = gw::projection::projectDistorted(K, p);
        worst = std::max(worst, (again - Eigen::Vector2d(u, v)).norm());
        largestShift = std::max(largestShift, (gw::projection::undistortPixel(K, u, v) - Eigen::Vector2d(u, v)).norm());
      }
    qInfo("worst round trip %.2e px; the lens moves pixels by up to %.1f px", worst, largestShift);
    QVERIFY2(worst < 0.01, qPrintable(QString("worst round trip %1 px").arg(worst)));
    QVERIFY2(largestShift > 20, qPrintable(QString("the lens moves pixels by only %1 px").arg(largestShift)));
  }

  void points_project_then_back_project_to_themselves() {
    const Intrinsics K = strongPlumbBob();
    for (double x : {-0.5, -0.1, 0.0, 0.3, 0.55})
      for (double y : {-0.4, 0.0, 0.35}) {
        const Eigen::Vector3d p(x, y, 1.2);
        const Eigen::Vector2d raw = gw::projection::projectDistorted(K, p);
        const Eigen::Vector2d pinhole = K.project(p);
        QVERIFY((raw - pinhole).norm() > 0 || (x == 0 && y == 0));
        const Eigen::Vector3d back = gw::projection::backProjectDistorted(K, raw.x(), raw.y(), p.z());
        const Eigen::Vector2d reprojected = gw::projection::projectDistorted(K, back);
        QVERIFY2((reprojected - raw).norm() < 0.01, qPrintable(QString("%1 px").arg((reprojected - raw).norm())));
        QVERIFY((back - p).norm() < 1e-4);
      }
  }

  void undistorting_an_image_gives_the_pinhole_picture() {
    // The pinhole picture is a smooth pattern f(u, v); the raw image shows at each raw pixel
    // the pinhole pixel it comes from. Undistorting the raw image must give f back.
    Intrinsics K = strongPlumbBob();
    auto f = [](double u, double v) { return 127.5 + 100 * std::sin(u / 23.0) * std::cos(v / 31.0); };
    cv::Mat raw(K.height, K.width, CV_8UC3);
    for (int v = 0; v < K.height; ++v)
      for (int u = 0; u < K.width; ++u) {
        const Eigen::Vector2d p = gw::projection::undistortPixel(K, u, v);
        raw.at<cv::Vec3b>(v, u) = cv::Vec3b::all(cv::saturate_cast<uchar>(f(p.x(), p.y())));
      }
    cv::Mat depth(K.height, K.width, CV_32FC1, cv::Scalar(1.25f));
    gw::projection::undistortImages(raw, &depth, K);
    QVERIFY(!K.distorted());
    QCOMPARE(K.distortionModel, DistortionModel::None);
    double sum = 0;
    int n = 0;
    for (int v = 120; v < 360; v += 4)  // the centre, where the raw image covers the pinhole one
      for (int u = 160; u < 480; u += 4) {
        sum += std::abs(raw.at<cv::Vec3b>(v, u)[0] - f(u, v));
        ++n;
        QCOMPARE(depth.at<float>(v, u), 1.25f);
      }
    QVERIFY2(sum / n < 1.5, qPrintable(QString("mean difference %1 grey levels").arg(sum / n)));
  }

  void a_camera_calibration_yaml_is_read_with_its_distortion() {
    auto K = gw::sensors::loadCameraInfoYaml(scratchFile("ost.yaml", kOstYaml));
    QVERIFY2(K, K ? "" : K.error().c_str());
    QCOMPARE(K->fx, 517.3);
    QCOMPARE(K->fy, 516.5);
    QCOMPARE(K->cx, 318.6);
    QCOMPARE(K->cy, 255.3);
    QCOMPARE(K->width, 640);
    QCOMPARE(K->height, 480);
    QCOMPARE(K->distortionModel, DistortionModel::PlumbBob);
    QCOMPARE(K->distortion, (std::vector<double>{0.2624, -0.9531, -0.0054, 0.0026, 1.1633}));
    auto byExtension = gw::sensors::loadIntrinsicsFile(scratchFile("ost.yml", kOstYaml));
    QVERIFY(byExtension && byExtension->distorted());
  }

  void the_bundled_sample_calibration_reads() {
    auto K = gw::sensors::loadIntrinsicsFile(std::string(GW_SOURCE_DIR) + "/resources/samples/tum_fr1_camera_info.yaml");
    QVERIFY2(K, K ? "" : K.error().c_str());
    QVERIFY(K->distorted());
  }

  void bad_yaml_names_the_file_and_the_key_data() {
    QTest::addColumn<QString>("from");
    QTest::addColumn<QString>("to");
    QTest::addColumn<QString>("expected");
    QTest::newRow("no camera_matrix") << "camera_matrix:" << "camera_matrx:" << "missing key 'camera_matrix'";
    QTest::newRow("camera_matrix of 8 numbers")
        << "data: [517.3, 0, 318.6, 0, 516.5, 255.3, 0, 0, 1]" << "data: [517.3, 0, 318.6, 0, 516.5, 255.3, 0, 0]"
        << "key 'camera_matrix': holds 8 numbers but rows x cols is 9";
    QTest::newRow("a word among the numbers") << "0.2624, -0.9531" << "0.2624, minus"
                                              << "key 'distortion_coefficients': data[1] is not a finite number";
    QTest::newRow("unknown model") << "distortion_model: plumb_bob" << "distortion_model: equidistant"
                                   << "distortion_model 'equidistant' is not supported";
    QTest::newRow("plumb_bob with 4 coefficients") << "cols: 5\n  data: [0.2624, -0.9531, -0.0054, 0.0026, 1.1633]"
                                                   << "cols: 4\n  data: [0.2624, -0.9531, -0.0054, 0.0026]"
                                                   << "plumb_bob needs 5 coefficients, got 4";
    QTest::newRow("no image_width") << "image_width: 640" << "width: 640" << "missing key 'image_width'";
    QTest::newRow("negative height") << "image_height: 480" << "image_height: -480"
                                     << "key 'image_height': expected a positive whole number";
    QTest::newRow("a projection matrix of 3x3") << "cols: 4" << "cols: 3" << "key 'projection_matrix': 'cols' is 3, expected 4";
    QTest::newRow("not YAML") << "camera_matrix:\n  rows: 3" << "camera_matrix: [\n  rows: 3" << "not valid YAML";
  }
  void bad_yaml_names_the_file_and_the_key() {
    QFETCH(QString, from);
    QFETCH(QString, to);
    QFETCH(QString, expected);
    std::string text = kOstYaml;
    const auto at = text.find(from.toStdString());
    QVERIFY(at != std::string::npos);
    text.replace(at, size_t(from.size()), to.toStdString());
    const std::string path = scratchFile("bad.yaml", text);
    auto K = gw::sensors::loadCameraInfoYaml(path);
    QVERIFY(!K);
    QVERIFY2(QString::fromStdString(K.error()).startsWith(QString::fromStdString(path + ": ")), K.error().c_str());
    QVERIFY2(QString::fromStdString(K.error()).contains(expected), K.error().c_str());
  }

  void a_camera_info_message_keeps_its_distortion_and_its_frames_are_undistorted() {
    const nlohmann::json msg = {{"header", {{"stamp", {{"secs", 1}, {"nsecs", 0}}}, {"frame_id", "camera"}}},
                                {"width", 64}, {"height", 48}, {"distortion_model", "rational_polynomial"},
                                {"d", {0.3, -0.1, 0.001, 0.002, 0.01, 0.2, -0.05, 0.01}},
                                {"k", {60.0, 0.0, 31.5, 0.0, 60.0, 23.5, 0.0, 0.0, 1.0}}};
    auto info = gw::transport::decodeCameraInfo(msg, "/camera/color/camera_info");
    QVERIFY2(info, info ? "" : info.error().c_str());
    QCOMPARE(info->K.distortionModel, DistortionModel::RationalPolynomial);
    QCOMPARE(info->K.distortion.size(), size_t(8));
    gw::transport::RosImage colour, depth;
    colour.image = cv::Mat(48, 64, CV_8UC3, cv::Scalar(40, 80, 120));
    depth.image = cv::Mat(48, 64, CV_32FC1, cv::Scalar(2.0f));
    auto frame = gw::transport::rgbdFrame(colour, depth, info->K, 1000, "topics");
    QVERIFY2(frame, frame ? "" : frame.error().c_str());
    QVERIFY(!frame->K.distorted());
    // the centre pixel of the undistorted frame sees the point on the optical axis
    QVERIFY(frame->hasPoint(31, 23));
    QVERIFY(std::abs(frame->pointCamera(31, 23).x() + 0.5 * 2.0 / 60) < 1e-3);
    auto bad = msg;
    bad["distortion_model"] = "fisheye";
    QVERIFY(!gw::transport::decodeCameraInfo(bad, "/info"));
  }

  void camera_info_models_are_checked() {
    Intrinsics K = camera(DistortionModel::None, {});
    QVERIFY(gw::projection::setDistortion(K, "rational_polynomial", {1, 2, 3, 4, 5, 6, 7, 8}, "t"));
    QCOMPARE(K.distortionModel, DistortionModel::RationalPolynomial);
    QVERIFY(gw::projection::setDistortion(K, "", {0, 0, 0, 0, 0}, "t"));
    QVERIFY(!K.distorted());
    QVERIFY(!gw::projection::setDistortion(K, "", {0.1, 0, 0, 0, 0}, "t"));
    QVERIFY(!gw::projection::setDistortion(K, "plumb_bob", {0.1, std::nan(""), 0, 0, 0}, "t"));
  }
};

GW_TEST_APPLESS_MAIN(DistortionTest)

}  // namespace distortion_test

#include "distortion_test.moc"
