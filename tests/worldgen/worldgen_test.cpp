// Synthetic work cells: the same seed writes the same bytes; the files are an ordinary scene input
// that perception reads like real data; on a noise-free cell every marker lies within 1 cm of the
// true surface; the Kinect model drops and perturbs depth but keeps the labels exact; the LiDAR
// gives about 120,000 points; the reference plan reaches the goal under the verifier.
#include "perception/perception.h"
#include "plan/verifier.h"
#include "segmentation/segmentation.h"
#include "sensors/scene_description.h"
#include "support/scratch.h"
#include "support/test_main.h"
#include "worldgen/render.h"
#include "worldgen/writer.h"

#include <QtTest/QtTest>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace worldgen_test {

namespace fs = std::filesystem;
using namespace gw;

namespace {

std::string bytesOf(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string scratch(const std::string& name) {
  const fs::path dir = fs::path(gw::test::scratchDir()) / name;  // the folder CTest gives this test
  fs::remove_all(dir);
  return dir.string();
}

perception::PerceptionResult perceive(const std::string& dir) {
  auto description = sensors::loadSceneDescription(dir + "/scene.json");
  if (!description) qFatal("%s", description.error().c_str());
  auto frame = sensors::makeFrameSource(*description)->frame(0);
  if (!frame) qFatal("%s", frame.error().c_str());
  segmentation::ObjectNaming naming;
  for (const auto& o : description->objects) naming.known.push_back({o.label, o.name, o.fragile});
  segmentation::MaskFileSegmenter segmenter(description->masksPath, naming);
  auto result = perception::runPerception(std::move(*frame), {}, segmenter, perception::PerceptionOptions{});
  if (!result) qFatal("%s", result.error().c_str());
  return std::move(result).value();
}

}  // namespace

class WorldgenTest : public QObject {
  Q_OBJECT

 private slots:
  void the_same_seed_writes_the_same_bytes_and_another_seed_does_not() {
    for (bool noise : {false, true}) {
      worldgen::WorldgenOptions o;
      o.task = 3;
      o.seed = 11;
      o.kinectNoise = noise;
      const std::string a = scratch("same_a"), b = scratch("same_b"), c = scratch("same_c");
      QVERIFY(worldgen::writeWorkCell(o, a).ok());
      QVERIFY(worldgen::writeWorkCell(o, b).ok());
      o.seed = 12;
      QVERIFY(worldgen::writeWorkCell(o, c).ok());
      for (const char* f : {"scene.json", "rgb.png", "depth.png", "labels.png", "truth.json"}) {
        QVERIFY2(bytesOf(fs::path(a) / f) == bytesOf(fs::path(b) / f), f);
        QVERIFY(!bytesOf(fs::path(a) / f).empty());
      }
      QVERIFY(bytesOf(fs::path(a) / "truth.json") != bytesOf(fs::path(c) / "truth.json"));
    }
  }

  void every_task_has_its_objects_goal_and_reference_plan() {
    for (int task = 1; task <= 4; ++task) {
      const auto cell = worldgen::makeWorkCell(task, 5);
      QVERIFY(cell.find("headphone") >= 0);
      QVERIFY(cell.find("stand") >= 0);
      QCOMPARE(cell.find("hand") >= 0, task == 4);
      QCOMPARE(cell.destination.has_value(), task == 2 || task == 3);
      QVERIFY(!cell.taskText.empty());
      QVERIFY(cell.goal.is_array() && !cell.goal.empty());
      QVERIFY(cell.referencePlan["task_steps"].size() >= 8);
      for (const auto& o : cell.objects)
        for (const auto& g : o.graspPoints)
          QVERIFY2((g.array() >= 0).all() || o.name != "headphone", o.name.c_str());
    }
    // Task 2 starts with the headphone's band resting on the hook.
    const auto hanging = worldgen::makeWorkCell(2, 5);
    const Eigen::Vector3d bridge = hanging.objects[0].graspPoints.front();
    QVERIFY((bridge.head<2>() - hanging.hook.head<2>()).norm() < 1e-9);
    QVERIFY(bridge.z() > hanging.hook.z() && bridge.z() - hanging.hook.z() < 0.02);
  }

  void perception_puts_every_marker_within_a_centimetre_of_the_true_surface() {
    for (int task = 1; task <= 4; ++task) {
      worldgen::WorldgenOptions o;
      o.task = task;
      o.seed = 3;
      const std::string dir = scratch("markers_" + std::to_string(task));
      QVERIFY(worldgen::writeWorkCell(o, dir).ok());
      const auto cell = worldgen::makeWorkCell(task, 3);
      const auto view = worldgen::renderView(cell);
      const auto result = perceive(dir);
      QCOMPARE(result.markers.size(), cell.objects.size());
      for (const auto& m : result.markers) {
        QVERIFY2(m.hasMarker(), m.object.name.c_str());
        QVERIFY(cell.find(m.object.name) >= 0);
        const int label = cell.objects[static_cast<std::size_t>(cell.find(m.object.name))].label;
        double best = 1e9;
        for (int v = 0; v < view.labels.rows; ++v)
          for (int u = 0; u < view.labels.cols; ++u)
            if (view.labels.at<unsigned char>(v, u) == label)
              best = std::min(best, (view.basePoints[static_cast<std::size_t>(v * view.labels.cols + u)] - m.marker().base).norm());
        QVERIFY2(best < 0.01, (m.object.name + " is " + std::to_string(best) + " m from its true surface").c_str());
      }
    }
  }

  void kinect_noise_drops_and_perturbs_depth_but_keeps_the_labels_exact() {
    const auto cell = worldgen::makeWorkCell(1, 8);
    const auto clean = worldgen::renderView(cell);
    const auto noisy = worldgen::renderView(cell, {true, 8});
    QVERIFY(cv::countNonZero(clean.labels != noisy.labels) == 0);
    const int valid = cv::countNonZero(clean.depth > 0), kept = cv::countNonZero(noisy.depth > 0);
    QVERIFY2(kept < valid && kept > valid * 0.8, (std::to_string(kept) + " of " + std::to_string(valid)).c_str());
    cv::Mat both = (clean.depth > 0) & (noisy.depth > 0);
    cv::Mat diff;
    cv::absdiff(clean.depth, noisy.depth, diff);
    const double mean = cv::mean(diff, both)[0];
    QVERIFY2(mean > 0.0005 && mean < 0.01, std::to_string(mean).c_str());
  }

  // The default LiDAR (render.h: 64 beams over -24.9..+2 degrees, 2000 columns of 0.18 degrees)
  // inside the cell's closed room (floor, ceiling and four walls, all within its 30 m range): every
  // one of the 128,000 rays returns a point, in ray order (beam by beam), on its own ray.
  void the_default_lidar_returns_one_point_on_each_of_its_128000_rays() {
    const auto cell = worldgen::makeWorkCell(4, 2);
    const auto spec = worldgen::defaultLidar();
    QCOMPARE(spec.beams, 64);
    QCOMPARE(spec.columns, 2000);
    const auto scan = worldgen::scanLidar(cell, spec);
    QCOMPARE(scan.points.size(), std::size_t(128000));
    QCOMPARE(scan.labels.size(), scan.points.size());
    const double beamStepDeg = (2.0 - -24.9) / 63, columnStepDeg = 360.0 / 2000;
    for (std::size_t i = 0; i < scan.points.size(); ++i) {
      const Eigen::Vector3d p = scan.points[i].head<3>().cast<double>();
      const double elevation = std::asin(p.z() / p.norm()) * 180 / M_PI;
      const double azimuth = std::atan2(p.y(), p.x()) * 180 / M_PI;
      const double wantElevation = -24.9 + beamStepDeg * double(i / 2000), wantAzimuth = columnStepDeg * double(i % 2000);
      const double azimuthOff = std::remainder(azimuth - wantAzimuth, 360.0);
      if (std::abs(elevation - wantElevation) > 1e-3 || std::abs(azimuthOff) > 1e-3)
        QFAIL(qPrintable(QStringLiteral("point %1 (elevation %2, azimuth %3) is off its ray").arg(i).arg(elevation).arg(azimuth)));
    }
    // Two rays by hand. The sensor stands at (0.45, 1.05, 0.35) in the base frame, its x axis along
    // the base's -y. The top beam (+2 degrees) rises over everything on the table: at azimuth 0
    // (base -y) it meets the wall whose inner face is y = -2.75, 3.8 m away across the floor; at
    // azimuth 90 degrees (base +x) the wall whose inner face is x = 3.35, 2.9 m away.
    const double rise = std::tan(2.0 * M_PI / 180);
    const auto near = [&](std::size_t ray, const Eigen::Vector3d& want) {
      return (scan.points[ray].head<3>().cast<double>() - want).norm() < 1e-4 && scan.labels[ray] == 0;
    };
    QVERIFY(near(63 * 2000, Eigen::Vector3d(3.8, 0, 3.8 * rise)));
    QVERIFY(near(63 * 2000 + 500, Eigen::Vector3d(0, 2.9, 2.9 * rise)));
    QVERIFY(std::count_if(scan.labels.begin(), scan.labels.end(), [](int l) { return l == 1; }) > 50);
  }

  void the_reference_plan_reaches_the_goal_on_the_perceived_scene_without_findings() {
    for (int task = 1; task <= 4; ++task)
      for (std::uint64_t seed : {1u, 2u, 3u}) {
        worldgen::WorldgenOptions o;
        o.task = task;
        o.seed = seed;
        const std::string dir = scratch("reference_" + std::to_string(task) + "_" + std::to_string(seed));
        QVERIFY(worldgen::writeWorkCell(o, dir).ok());
        QVERIFY(perception::writePerceptionOutputs(perceive(dir), dir + "/perceived").ok());
        auto scene = plan::loadScene(dir + "/perceived/scene.json");
        QVERIFY2(scene.ok(), scene.error().c_str());
        const auto cell = worldgen::makeWorkCell(task, seed);
        auto reference = plan::planFromJson(cell.referencePlan);
        QVERIFY(reference.ok());
        const auto v = plan::verifyPlan(*reference, *scene, cell.taskText);
        const std::string what = "task " + std::to_string(task) + " seed " + std::to_string(seed) + " '" + cell.taskText + "': " + plan::toJson(v).dump();
        QVERIFY2(v.goal.known, what.c_str());
        QVERIFY2(v.clean(), what.c_str());
        QVERIFY2(v.taskSuccess, what.c_str());
      }
  }

  void a_bad_task_is_a_clear_error() {
    worldgen::WorldgenOptions o;
    o.task = 7;
    const auto st = worldgen::writeWorkCell(o, scratch("bad"));
    QVERIFY(!st.ok());
    QVERIFY(st.error().find("1, 2, 3 or 4") != std::string::npos);
  }
};

GW_TEST_GUILESS_MAIN(WorldgenTest)

}  // namespace worldgen_test

#include "worldgen_test.moc"
