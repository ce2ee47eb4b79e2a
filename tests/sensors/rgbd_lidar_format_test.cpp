// The rgbd-lidar input format (an RGB-D pair with a LiDAR scan fused in, file_formats.h): the four
// files open in any order, with a JSON extrinsic or a KITTI calibration, into the frame the scene
// file naming them gives; a wrong extrinsic file, a missing scan and a scan with no point in view
// are clear errors naming the file; a drop of the pair and a scan without its extrinsic is refused
// with what is missing.
#include "projection/fusion.h"
#include "sensors/file_formats.h"
#include "sensors/scene_description.h"
#include "support/scratch.h"
#include "support/test_main.h"
#include "worldgen/writer.h"

#include <QtTest>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>

namespace rgbd_lidar_format_test {

using namespace gw;

namespace {

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// A KITTI object calib.txt whose transform is `T` and whose P2 is `K` with no offset.
void writeKittiCalib(const std::string& path, const Intrinsics& K, const Eigen::Affine3d& T) {
  std::ofstream out(path);
  char line[512];
  std::snprintf(line, sizeof line, "P2: %.9e 0 %.9e 0 0 %.9e %.9e 0 0 0 1 0\n", K.fx, K.cx, K.fy, K.cy);
  out << line << "R0_rect: 1 0 0 0 1 0 0 0 1\nTr_velo_to_cam:";
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) {
      std::snprintf(line, sizeof line, " %.12e", T.matrix()(r, c));
      out << line;
    }
  out << "\n";
}

int differingPixels(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return -1;
  cv::Mat na, nb;
  a.reshape(1).convertTo(na, CV_32F), b.reshape(1).convertTo(nb, CV_32F);
  cv::patchNaNs(na, -7), cv::patchNaNs(nb, -7);
  cv::Mat diff;
  cv::absdiff(na, nb, diff);
  return cv::countNonZero(diff > 1e-6f);
}

}  // namespace

class RgbdLidarFormatTest : public QObject {
  Q_OBJECT

  std::string dir_;
  sensors::SceneDescription scene_;
  sensors::FormatOptions options_;
  sensors::RgbdLidarFormat format_;

  std::string file(const char* name) const { return dir_ + "/" + name; }
  std::vector<std::string> fourFiles(const std::string& extrinsic) const {
    return {extrinsic, file("lidar.bin"), file("depth.png"), file("rgb.png")};  // any order
  }

 private slots:
  void initTestCase() {
    dir_ = test::scratchRoot() + "/cell";
    worldgen::WorldgenOptions options;
    options.task = 1;
    options.seed = 7321;
    options.lidar = true;
    options.depthDropout = "headphone";
    const Status st = worldgen::writeWorkCell(options, dir_);
    QVERIFY2(st.ok(), st.error().c_str());
    auto scene = sensors::loadSceneDescription(file("scene_fused.json"));
    QVERIFY2(scene.ok(), scene.error().c_str());
    scene_ = *scene;
    QCOMPARE(scene_.kind, sensors::SceneInputKind::RgbdLidar);
    options_.depthScale = scene_.depthScale;
    options_.K = scene_.intrinsics;
  }

  void the_four_files_open_into_the_scene_files_fused_frame() {
    auto fromScene = sensors::makeFrameSource(scene_)->frame(0);
    QVERIFY2(fromScene.ok(), fromScene.error().c_str());
    QVERIFY(format_.supports(fourFiles(file("lidar_to_camera.json"))));

    // A JSON extrinsic, and a KITTI calib.txt holding the same transform: the scene file's frame.
    const std::string calib = file("calib.txt");
    writeKittiCalib(calib, scene_.intrinsics, scene_.lidarCalibration.lidarToCamera);
    for (const std::string& extrinsic : {file("lidar_to_camera.json"), calib}) {
      auto opened = format_.open(fourFiles(extrinsic), options_);
      QVERIFY2(opened.ok(), opened.error().c_str());
      QCOMPARE(opened->source->frameCount(), 1);
      QVERIFY(opened->lidar.has_value());
      QCOMPARE(opened->lidar->scanPath, file("lidar.bin"));
      QCOMPARE(opened->lidar->calibration.source, extrinsic);
      QVERIFY(opened->lidar->calibration.lidarToCamera.matrix().isApprox(scene_.lidarCalibration.lidarToCamera.matrix(), 1e-9));
      auto frame = opened->source->frame(0);
      QVERIFY2(frame.ok(), frame.error().c_str());
      QVERIFY(projection::isFusedFrame(*frame));
      QCOMPARE(differingPixels(frame->xyz, fromScene->xyz), 0);
      QCOMPARE(differingPixels(frame->lidarIndex, fromScene->lidarIndex), 0);
      QVERIFY2(contains(frame->source, "lidar.bin"), frame->source.c_str());
    }
    // The scene file's own input says where its scan and extrinsic are, as the format does.
    sensors::SceneFileFormat sceneFormat;
    auto opened = sceneFormat.open({file("scene_fused.json")}, {});
    QVERIFY2(opened.ok(), opened.error().c_str());
    QVERIFY(opened->lidar.has_value());
    QCOMPARE(opened->lidar->scanPath, scene_.lidarPath);
  }

  void a_wrong_extrinsic_file_is_an_error_naming_it_data() {
    QTest::addColumn<QString>("name");
    QTest::addColumn<QString>("content");
    QTest::addColumn<QString>("problem");
    QTest::newRow("json not a matrix") << "not_matrix.json" << R"({"lidar_to_camera": [1, 2, 3]})" << "lidar_to_camera";
    QTest::newRow("json other key") << "other_key.json" << R"({"camera_to_base": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]})"
                                    << "expected a 4x4 matrix";
    QTest::newRow("json not json") << "garbage.json" << "lidar to camera: identity" << "garbage.json";
    QTest::newRow("kitti without Tr_velo_to_cam") << "no_tr.txt" << "P2: 500 0 320 0 0 500 240 0 0 0 1 0\nR0_rect: 1 0 0 0 1 0 0 0 1\n"
                                                  << "Tr_velo_to_cam";
    QTest::newRow("kitti empty") << "empty.txt" << "" << "empty.txt";
  }
  void a_wrong_extrinsic_file_is_an_error_naming_it() {
    QFETCH(QString, name);
    QFETCH(QString, content);
    QFETCH(QString, problem);
    const std::string path = file(qPrintable(name));
    std::ofstream(path) << content.toStdString();
    auto opened = format_.open(fourFiles(path), options_);
    QVERIFY(!opened.ok());
    QVERIFY2(contains(opened.error(), path), opened.error().c_str());
    QVERIFY2(contains(opened.error(), problem.toStdString()), opened.error().c_str());
  }

  void a_missing_scan_is_an_error_naming_it() {
    const std::string missing = file("no_such_scan.bin");
    auto opened = format_.open({file("rgb.png"), file("depth.png"), missing, file("lidar_to_camera.json")}, options_);
    QVERIFY(!opened.ok());
    QVERIFY2(contains(opened.error(), missing), opened.error().c_str());
    // A scan that is there but is not one (a KITTI .bin is 16 bytes a point): named when the frame is read.
    const std::string truncated = file("truncated.bin");
    std::ofstream(truncated) << "0123456789";
    opened = format_.open({file("rgb.png"), file("depth.png"), truncated, file("lidar_to_camera.json")}, options_);
    QVERIFY2(opened.ok(), opened.error().c_str());
    auto frame = opened->source->frame(0);
    QVERIFY(!frame.ok());
    QVERIFY2(contains(frame.error(), truncated), frame.error().c_str());
  }

  void a_scan_with_no_point_in_view_names_the_scan_and_the_extrinsic() {
    Eigen::Affine3d away = scene_.lidarCalibration.lidarToCamera;
    away.translation() += Eigen::Vector3d(0, 0, -100);  // every point 100 m behind the camera
    const std::string path = file("behind.json");
    nlohmann::json matrix = nlohmann::json::array();
    for (int r = 0; r < 4; ++r) {
      matrix.push_back(nlohmann::json::array());
      for (int c = 0; c < 4; ++c) matrix.back().push_back(away.matrix()(r, c));
    }
    std::ofstream(path) << nlohmann::json{{"lidar_to_camera", matrix}}.dump();
    auto opened = format_.open(fourFiles(path), options_);
    QVERIFY2(opened.ok(), opened.error().c_str());
    auto frame = opened->source->frame(0);
    QVERIFY(!frame.ok());
    QVERIFY2(contains(frame.error(), file("lidar.bin")) && contains(frame.error(), "no LiDAR point") &&
                 contains(frame.error(), path),
             frame.error().c_str());
  }

  void files_that_are_not_the_four_are_refused_with_what_is_missing() {
    // Two colour images: no depth among them.
    auto opened = format_.open({file("rgb.png"), file("rgb.png"), file("lidar.bin"), file("lidar_to_camera.json")}, options_);
    QVERIFY(!opened.ok());
    QVERIFY2(contains(opened.error(), "16-bit depth"), opened.error().c_str());
    // Three files, or two scans: not this format's.
    QVERIFY(!format_.supports({file("rgb.png"), file("depth.png"), file("lidar.bin")}));
    QVERIFY(!format_.supports({file("rgb.png"), file("depth.png"), file("lidar.bin"), file("lidar.bin")}));
    opened = format_.open({file("rgb.png"), file("depth.png"), file("lidar.bin")}, options_);
    QVERIFY(!opened.ok());
    QVERIFY2(contains(opened.error(), "four files"), opened.error().c_str());
    // A drop of the pair and the scan alone: the registry says the extrinsic is missing.
    sensors::FormatRegistry registry;
    registry.add(std::make_unique<sensors::RgbdPairFormat>());
    registry.add(std::make_unique<sensors::RgbdLidarFormat>());
    auto found = registry.find({file("rgb.png"), file("depth.png"), file("lidar.bin")});
    QVERIFY(!found.ok());
    QVERIFY2(contains(found.error(), "extrinsic"), found.error().c_str());
    found = registry.find(fourFiles(file("lidar_to_camera.json")));
    QVERIFY2(found.ok(), found.error().c_str());
    QCOMPARE((*found)->name(), std::string("rgbd-lidar"));
    // A depth scale that is not positive.
    sensors::FormatOptions zero = options_;
    zero.depthScale = 0;
    opened = format_.open(fourFiles(file("lidar_to_camera.json")), zero);
    QVERIFY(!opened.ok());
    QVERIFY2(contains(opened.error(), "depth scale"), opened.error().c_str());
  }
};

GW_TEST_GUILESS_MAIN(RgbdLidarFormatTest)

}  // namespace rgbd_lidar_format_test

#include "rgbd_lidar_format_test.moc"
