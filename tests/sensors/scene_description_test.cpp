// Scene files: every input form, the Redwood sequence played with its trajectory (frame i at
// camera_to_base * pose_0^-1 * pose_i), objects, masks and task, and paths relative to the file.
#include "sensors/scene_description.h"
#include "sensors/trajectory.h"
#include "support/test_files.h"
#include "support/test_main.h"

#include <QtTest>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace scene_description_test {

using namespace gw;
using nlohmann::json;

namespace {

// The shared data folder as seen from the test's scratch folder, so scene files use real
// relative paths.
std::string dataFromTmp(const std::string& relative) {
  const auto tmpDir = std::filesystem::path(test::tmpPath("x")).parent_path();
  return std::filesystem::relative(test::dataPath(relative), tmpDir).string();
}

std::string writeScene(const std::string& name, const json& j) {
  const std::string path = test::tmpPath(name);
  test::writeBytes(path, j.dump(2));
  return path;
}

json cameraToBase() {
  return json::array({{0, 0, 1, 0.1}, {-1, 0, 0, 0.2}, {0, -1, 0, 0.9}, {0, 0, 0, 1}});
}

json redwoodSequence(bool withTrajectory) {
  json seq = {{"rgb", json::array()},
              {"depth", json::array()},
              {"depth_scale", 1000},
              {"intrinsics", dataFromTmp("redwood_livingroom/camera_primesense.json")}};
  for (int i = 0; i < 5; ++i) {
    seq["rgb"].push_back(dataFromTmp("redwood_livingroom/color/0000" + std::to_string(i) + ".jpg"));
    seq["depth"].push_back(
        dataFromTmp("redwood_livingroom/depth/0000" + std::to_string(i) + ".png"));
  }
  if (withTrajectory) seq["trajectory"] = dataFromTmp("redwood_livingroom/trajectory.log");
  return seq;
}

}  // namespace

class SceneDescriptionTest : public QObject {
  Q_OBJECT

 private slots:
  void redwood_sequence_plays_with_its_trajectory() {
    const std::string path = writeScene("redwood.json", {{"name", "living room"},
                                                         {"camera_to_base", cameraToBase()},
                                                         {"sequence", redwoodSequence(true)}});
    auto scene = sensors::loadSceneDescription(path);
    QVERIFY2(scene.ok(), scene.error().c_str());
    QCOMPARE(scene->name, std::string("living room"));
    QVERIFY(scene->isSequence);
    auto source = sensors::makeFrameSource(*scene);
    QCOMPARE(source->frameCount(), 5);
    QCOMPARE(source->frameRateHz(), 30.0);
    auto poses = sensors::loadTrajectoryLog(test::dataPath("redwood_livingroom/trajectory.log"));
    QVERIFY2(poses.ok(), poses.error().c_str());
    Eigen::Isometry3d C = Eigen::Isometry3d::Identity();
    C.matrix() << 0, 0, 1, 0.1, -1, 0, 0, 0.2, 0, -1, 0, 0.9, 0, 0, 0, 1;

    std::vector<Frame> frames;
    for (int i = 0; i < 5; ++i) {
      auto f = source->frame(i);
      QVERIFY2(f.ok(), f.error().c_str());
      QCOMPARE(f->timestampS, i / 30.0);
      const Eigen::Isometry3d expected = C * (*poses)[0].inverse() * (*poses)[size_t(i)];
      QVERIFY((f->cameraToBase.matrix() - expected.matrix()).norm() < 1e-12);
      frames.push_back(std::move(*f));
    }
    QVERIFY(frames[0].cameraToBase.isApprox(C));
    QVERIFY(!frames[4].cameraToBase.isApprox(C));

    // The poses are real: a static point seen in frame 0 lands, through frame 4's pose, where
    // frame 4 sees the same surface (rendered scene, exact depth).
    std::vector<double> errors;
    for (int v = 40; v < 480; v += 40) {
      for (int u = 40; u < 640; u += 40) {
        if (!frames[0].hasPoint(u, v)) continue;
        const Eigen::Vector3d inCam4 = frames[4].cameraToBase.inverse() * frames[0].pointBase(u, v);
        const Eigen::Vector2d px = frames[4].K.project(inCam4);
        const int pu = int(std::lround(px.x())), pv = int(std::lround(px.y()));
        if (pu < 0 || pv < 0 || pu >= 640 || pv >= 480 || !frames[4].hasPoint(pu, pv)) continue;
        errors.push_back(std::abs(frames[4].pointCamera(pu, pv).z() - inCam4.z()));
      }
    }
    QVERIFY(errors.size() > 100);
    std::nth_element(errors.begin(), errors.begin() + long(errors.size() / 2), errors.end());
    const double median = errors[errors.size() / 2];
    // Measured: 5 mm median; ignoring the motion gives 8 cm (mean), inverted poses 17 cm.
    qInfo("Redwood: %zu points of frame 0 re-found in frame 4, median depth disagreement %.4f m",
          errors.size(), median);
    QVERIFY(median < 0.02);
  }

  void sequence_without_trajectory_keeps_camera_to_base_for_every_frame() {
    const std::string path = writeScene(
        "still.json", {{"camera_to_base", cameraToBase()}, {"sequence", redwoodSequence(false)}});
    auto scene = sensors::loadSceneDescription(path);
    QVERIFY2(scene.ok(), scene.error().c_str());
    QCOMPARE(scene->frameCameraToBase.size(), size_t(5));
    for (const auto& T : scene->frameCameraToBase) QVERIFY(T.isApprox(scene->cameraToBase));
    QCOMPARE(scene->name, std::string("still"));  // the file's stem
  }

  void every_input_form_gives_a_frame_data() {
    QTest::addColumn<QString>("input");
    QTest::addColumn<int>("width");
    QTest::addColumn<bool>("lidar");
    QTest::newRow("pcd")
        << QString::fromStdString(
               json{{"pcd", dataFromTmp("pcd/milk_cartoon_all_small_clorox.pcd")}}.dump())
        << 640 << false;
    QTest::newRow("rgbd_inline_intrinsics")
        << QString::fromStdString(json{{"rgb", dataFromTmp("tum/TUM_color.png")},
                                       {"depth", dataFromTmp("tum/TUM_depth.png")},
                                       {"depth_scale", 5000},
                                       {"intrinsics", {525, 525, 319.5, 239.5}}}
                                      .dump())
        << 640 << false;
    QTest::newRow("kitti")
        << QString::fromStdString(
               json{{"image", dataFromTmp("kitti/000008/image_2.png")},
                    {"lidar", test::dataPath("kitti/000008/velodyne.bin")},  // absolute works too
                    {"kitti_calib", dataFromTmp("kitti/000008/calib.txt")}}
                   .dump())
        << 1242 << true;
    QTest::newRow("explicit_lidar_to_camera")
        << QString::fromStdString(
               json{{"image", dataFromTmp("kitti/000008/image_2.png")},
                    {"lidar", dataFromTmp("kitti/000008/velodyne.bin")},
                    {"intrinsics", {721.5377, 721.5377, 609.5593, 172.854}},
                    {"lidar_to_camera",
                     {{0, -1, 0, 0}, {0, 0, -1, -0.08}, {1, 0, 0, -0.27}, {0, 0, 0, 1}}}}
                   .dump())
        << 1242 << true;
  }
  void every_input_form_gives_a_frame() {
    QFETCH(QString, input);
    QFETCH(int, width);
    QFETCH(bool, lidar);
    const json j = {
        {"input", json::parse(input.toStdString())},
        {"camera_to_base", cameraToBase()},
        {"objects",
         {{{"label", 1}, {"name", "mug"}, {"fragile", true}}, {{"label", 2}, {"name", "box"}}}},
        {"masks", dataFromTmp("tum/TUM_depth.png")},
        {"task", "put the mug in the box"}};
    auto scene = sensors::loadSceneDescription(writeScene("form.json", j));
    QVERIFY2(scene.ok(), scene.error().c_str());
    QCOMPARE(scene->objects.size(), size_t(2));
    QVERIFY(scene->object(1) && scene->object(1)->fragile && scene->object(1)->name == "mug");
    QVERIFY(scene->object(2) && !scene->object(2)->fragile);
    QVERIFY(scene->object(3) == nullptr);
    QCOMPARE(scene->task, std::string("put the mug in the box"));
    QVERIFY(std::filesystem::exists(scene->masksPath));
    auto source = sensors::makeFrameSource(*scene);
    QCOMPARE(source->frameCount(), 1);
    auto frame = source->frame(0);
    QVERIFY2(frame.ok(), frame.error().c_str());
    QCOMPARE(frame->width(), width);
    QCOMPARE(frame->fromLidar(), lidar);
    QVERIFY(frame->cameraToBase.isApprox(scene->cameraToBase));
    QVERIFY(!frame->cameraToBase.isApprox(Eigen::Isometry3d::Identity()));
  }
};

GW_TEST_APPLESS_MAIN(SceneDescriptionTest)

}  // namespace scene_description_test

#include "scene_description_test.moc"
