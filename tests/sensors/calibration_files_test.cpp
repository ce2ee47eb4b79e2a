// The camera's calibration files as users have them: "fx,fy,cx,cy" text, Open3D's
// PinholeCameraIntrinsic JSON (column-major intrinsic_matrix), ROS camera_info YAML, and the
// camera-to-base file `groundwork calibrate` writes (or a bare 4x4). Each valid form gives the
// numbers written in it; each broken one is refused naming the file and the problem.
#include "sensors/camera_to_base_file.h"
#include "sensors/intrinsics_io.h"
#include "support/test_files.h"
#include "support/test_main.h"

#include <QtTest>

#include <cmath>

namespace calibration_files_test {

using namespace gw;

namespace {

std::string write(const std::string& name, const std::string& text) {
  const std::string path = test::tmpPath(name);
  test::writeBytes(path, text);
  return path;
}

const char* kOst = R"(image_width: 640
image_height: 480
camera_name: head_camera
camera_matrix:
  rows: 3
  cols: 3
  data: [525.5, 0, 319.75, 0, 524.25, 239.5, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0.1, -0.2, 0.001, 0.002, 0.05]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [525.5, 0, 319.75, 0, 0, 524.25, 239.5, 0, 0, 0, 1, 0]
)";

std::string ostWith(const std::string& from, const std::string& to) {
  std::string s = kOst;
  const auto at = s.find(from);
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

}  // namespace

class CalibrationFilesTest : public QObject {
  Q_OBJECT

 private slots:
  void intrinsics_text_gives_its_four_numbers() {
    auto K = sensors::parseIntrinsics(" 525.5, 524.25 ,319.75,239.5");
    QVERIFY2(K.ok(), K.ok() ? "" : K.error().c_str());
    QCOMPARE(K->fx, 525.5);
    QCOMPARE(K->fy, 524.25);
    QCOMPARE(K->cx, 319.75);
    QCOMPARE(K->cy, 239.5);
    QCOMPARE(K->width, 0);  // taken from the image later
  }

  void bad_intrinsics_text_is_refused_with_its_reason_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<QString>("reason");
    QTest::newRow("three numbers") << "525,525,319" << "expected 4 numbers fx,fy,cx,cy, got 3";
    QTest::newRow("a word") << "525,abc,319,239" << "'abc' is not a number";
    QTest::newRow("infinite") << "525,inf,319,239" << "must be finite numbers";
    QTest::newRow("negative focal length") << "-525,525,319,239" << "must be positive";
    QTest::newRow("empty item") << "525,,319,239" << "is not a number";
  }
  void bad_intrinsics_text_is_refused_with_its_reason() {
    QFETCH(QString, text);
    QFETCH(QString, reason);
    auto K = sensors::parseIntrinsics(text.toStdString());
    QVERIFY(!K.ok());
    QVERIFY2(K.error().find(reason.toStdString()) != std::string::npos, K.error().c_str());
    QVERIFY2(K.error().find("intrinsics '" + text.toStdString() + "'") == 0, K.error().c_str());
  }

  void open3d_json_is_column_major() {
    const std::string path = write("open3d.json", R"({"width": 640, "height": 480,
      "intrinsic_matrix": [525.5, 0, 0, 0, 524.25, 0, 319.75, 239.5, 1]})");
    auto K = sensors::loadIntrinsicsFile(path);
    QVERIFY2(K.ok(), K.ok() ? "" : K.error().c_str());
    QCOMPARE(K->fx, 525.5);
    QCOMPARE(K->fy, 524.25);
    QCOMPARE(K->cx, 319.75);
    QCOMPARE(K->cy, 239.5);
    QCOMPARE(K->width, 640);
    QCOMPARE(K->height, 480);
  }

  void bad_open3d_json_is_refused_with_its_reason_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<QString>("reason");
    QTest::newRow("not an object") << "[1, 2]" << "expected a JSON object with intrinsic_matrix";
    QTest::newRow("eight numbers") << R"({"intrinsic_matrix": [1, 0, 0, 0, 1, 0, 0, 0]})"
                                   << "must be an array of 9 numbers";
    QTest::newRow("a string in it") << R"({"intrinsic_matrix": [1, 0, 0, 0, 1, 0, 0, "x", 1]})"
                                    << "holds a non-number";
    QTest::newRow("row-major by mistake") << R"({"intrinsic_matrix": [525, 0, 319, 0, 525, 239, 0, 0, 1]})"
                                          << "is not a pinhole matrix without skew";
    QTest::newRow("zero width") << R"({"width": 0, "intrinsic_matrix": [525, 0, 0, 0, 525, 0, 319, 239, 1]})"
                                << "'width' must be a positive integer";
    QTest::newRow("negative fx") << R"({"intrinsic_matrix": [-525, 0, 0, 0, 525, 0, 319, 239, 1]})"
                                 << "must be positive";
    QTest::newRow("not JSON") << "{width: 640" << "is not valid JSON";
  }
  void bad_open3d_json_is_refused_with_its_reason() {
    QFETCH(QString, text);
    QFETCH(QString, reason);
    const std::string path = write("bad_open3d.json", text.toStdString());
    auto K = sensors::loadIntrinsicsJson(path);
    QVERIFY(!K.ok());
    QVERIFY2(K.error().find(path) == 0, K.error().c_str());
    QVERIFY2(K.error().find(reason.toStdString()) != std::string::npos, K.error().c_str());
  }

  void camera_info_yaml_gives_the_matrix_and_the_distortion() {
    const std::string path = write("ost.yaml", kOst);
    auto K = sensors::loadIntrinsicsFile(path);
    QVERIFY2(K.ok(), K.ok() ? "" : K.error().c_str());
    QCOMPARE(K->fx, 525.5);
    QCOMPARE(K->fy, 524.25);
    QCOMPARE(K->cx, 319.75);  // row-major here: data[2]
    QCOMPARE(K->cy, 239.5);
    QCOMPARE(K->width, 640);
    QCOMPARE(K->height, 480);
    QCOMPARE(K->distortionModel, DistortionModel::PlumbBob);
    QCOMPARE(K->distortion, (std::vector<double>{0.1, -0.2, 0.001, 0.002, 0.05}));
    QVERIFY(K->distorted());
  }

  void bad_camera_info_yaml_is_refused_with_its_reason_data() {
    QTest::addColumn<QString>("from");
    QTest::addColumn<QString>("to");
    QTest::addColumn<QString>("reason");
    QTest::newRow("no width") << "image_width: 640\n" << "" << "missing key 'image_width'";
    QTest::newRow("fractional height") << "image_height: 480" << "image_height: 480.5"
                                       << "key 'image_height': expected a positive whole number";
    QTest::newRow("camera matrix 2 rows") << "camera_matrix:\n  rows: 3" << "camera_matrix:\n  rows: 2"
                                          << "key 'camera_matrix': 'rows' is 2, expected 3";
    QTest::newRow("skewed camera matrix") << "data: [525.5, 0, 319.75" << "data: [525.5, 3, 319.75"
                                          << "key 'camera_matrix' is not a pinhole matrix without skew";
    QTest::newRow("a word in the data") << "0, 0, 1]\ndistortion_model" << "0, 0, x]\ndistortion_model"
                                        << "key 'camera_matrix': data[8] is not a finite number";
    QTest::newRow("count not rows x cols") << "cols: 5\n  data: [0.1, -0.2, 0.001, 0.002, 0.05]"
                                           << "cols: 5\n  data: [0.1, -0.2, 0.001, 0.002]"
                                           << "holds 4 numbers but rows x cols is 5";
    QTest::newRow("model without coefficients")
        << "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [0.1, -0.2, 0.001, 0.002, 0.05]\n" << ""
        << "missing key 'distortion_coefficients'";
    QTest::newRow("projection 3x3") << "projection_matrix:\n  rows: 3\n  cols: 4" << "projection_matrix:\n  rows: 3\n  cols: 3"
                                    << "key 'projection_matrix': 'cols' is 3, expected 4";
    QTest::newRow("not a mapping") << kOst << "- just\n- a list\n" << "expected a camera_info YAML mapping";
    QTest::newRow("not YAML") << "image_width: 640" << "image_width: [640" << "not valid YAML";
  }
  void bad_camera_info_yaml_is_refused_with_its_reason() {
    QFETCH(QString, from);
    QFETCH(QString, to);
    QFETCH(QString, reason);
    const std::string text = ostWith(from.toStdString(), to.toStdString());
    QVERIFY(text != kOst);
    const std::string path = write("bad_ost.yaml", text);
    auto K = sensors::loadCameraInfoYaml(path);
    QVERIFY(!K.ok());
    QVERIFY2(K.error().find(path) == 0, K.error().c_str());
    QVERIFY2(K.error().find(reason.toStdString()) != std::string::npos, K.error().c_str());
  }

  void intrinsics_fit_an_image_of_their_size_only() {
    Intrinsics K{500, 500, 319.5, 239.5, 0, 0};
    QVERIFY(sensors::fitIntrinsicsToImage(K, 640, 480, "rgb.png").ok());
    QCOMPARE(K.width, 640);
    QCOMPARE(K.height, 480);
    const Status other = sensors::fitIntrinsicsToImage(K, 1280, 960, "big.png");
    QVERIFY(!other.ok());
    QVERIFY2(other.error().find("big.png: image is 1280x960 but the intrinsics are for") == 0, other.error().c_str());
  }

  void a_camera_to_base_file_gives_its_transform_and_marks() {
    const std::string path = write("camera_to_base.json", R"({"camera_to_base": [[1, 0, 0, 0.1], [0, 1, 0, 0.2],
      [0, 0, 1, 0.3], [0, 0, 0, 1]], "guess": true, "note": "table frame, not calibrated"})");
    auto f = sensors::loadCameraToBaseFile(path);
    QVERIFY2(f.ok(), f.ok() ? "" : f.error().c_str());
    QVERIFY(f->cameraToBase.translation().isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
    QVERIFY(f->cameraToBase.linear().isIdentity());
    QVERIFY(f->guess);
    QCOMPARE(f->note, std::string("table frame, not calibrated"));
    // A bare matrix: a calibration, no note.
    const std::string bare = write("bare.json", "[[0, -1, 0, 0.5], [1, 0, 0, 0], [0, 0, 1, 0.8], [0, 0, 0, 1]]");
    auto b = sensors::loadCameraToBaseFile(bare);
    QVERIFY2(b.ok(), b.ok() ? "" : b.error().c_str());
    QVERIFY((b->cameraToBase * Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(0.5, 1, 0.8)));
    QVERIFY(!b->guess);
    QVERIFY(b->note.empty());
  }

  void bad_camera_to_base_files_are_refused_with_their_reason_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<QString>("reason");
    QTest::newRow("no key") << R"({"transform": []})" << "expected {\"camera_to_base\": 4x4, ...}";
    QTest::newRow("guess not a boolean")
        << R"({"camera_to_base": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]], "guess": "yes"})"
        << "guess: expected true or false";
    QTest::newRow("note not a string")
        << R"({"camera_to_base": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]], "note": 3})"
        << "note: expected a string";
    QTest::newRow("rows of 3") << R"({"camera_to_base": [[1,0,0],[0,1,0],[0,0,1]]})"
                               << "camera_to_base: every row must have 4 numbers";
    QTest::newRow("a bare matrix of 9") << "[1,0,0,0,1,0,0,0,1]" << "expected 16 numbers (4x4), got 9";
    QTest::newRow("not JSON") << "camera_to_base = identity" << "is not valid JSON";
  }
  void bad_camera_to_base_files_are_refused_with_their_reason() {
    QFETCH(QString, text);
    QFETCH(QString, reason);
    const std::string path = write("bad_camera_to_base.json", text.toStdString());
    auto f = sensors::loadCameraToBaseFile(path);
    QVERIFY(!f.ok());
    QVERIFY2(f.error().find(path) == 0, f.error().c_str());
    QVERIFY2(f.error().find(reason.toStdString()) != std::string::npos, f.error().c_str());
  }
};

GW_TEST_APPLESS_MAIN(CalibrationFilesTest)

}  // namespace calibration_files_test

#include "calibration_files_test.moc"
