// What `groundwork perceive` writes without masks beyond the tabletop: labels.png (16-bit, pixel =
// the object's label in scene.json) for every scene, the support and wall planes and the
// workspace in scene.json, and LiDAR objects from clusters: every KITTI car of label_2.txt gets
// a marker inside its box.
#include "perception/perception.h"
#include "sensors/lidar_input.h"
#include "sensors/pcd_input.h"
#include "support/scratch.h"
#include "support/synthetic_frames.h"
#include "support/test_main.h"

#include <QtTest>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <fstream>
#include <sstream>

namespace any_cell_outputs_test {

using namespace gw;

namespace {

nlohmann::json readJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

}  // namespace

class AnyCellOutputsTest : public QObject {
  Q_OBJECT

 private slots:
  void labels_png_holds_the_scene_json_labels_data() {
    QTest::addColumn<QString>("file");
    QTest::newRow("mug") << "pcd/table_scene_mug_stereo_textured.pcd";
    QTest::newRow("milk") << "pcd/milk_cartoon_all_small_clorox.pcd";
  }
  void labels_png_holds_the_scene_json_labels() {
    QFETCH(QString, file);
    auto frame = sensors::loadOrganizedPcd(test::sharedData(file.toStdString()));
    QVERIFY2(frame.ok(), frame.error().c_str());
    segmentation::TabletopSegmenter segmenter;
    auto result = perception::runPerception(*frame, {}, segmenter, perception::PerceptionOptions{});
    QVERIFY2(result.ok(), result.error().c_str());
    const std::string dir = std::string(gw::test::scratchDir()) + "/" + file.section('/', 1).toStdString();
    QVERIFY(perception::writePerceptionOutputs(*result, dir).ok());
    const cv::Mat labels = cv::imread(dir + "/labels.png", cv::IMREAD_UNCHANGED);
    QCOMPARE(labels.type(), CV_16UC1);
    QCOMPARE(labels.cols, 640);
    const nlohmann::json scene = readJson(dir + "/scene.json");
    QVERIFY(!scene["objects"].empty());
    for (const auto& o : scene["objects"]) {
      const int label = o["label"].get<int>();
      const int pixels = cv::countNonZero(labels == label);
      QCOMPARE(pixels, o["mask_pixels"].get<int>());
    }
    int listed = 0;
    for (const auto& o : scene["objects"]) listed += o["mask_pixels"].get<int>();
    QCOMPARE(cv::countNonZero(labels), listed);
    // The table is the main support among the scene's planes.
    QVERIFY(scene.contains("table_plane_base"));
    bool main = false;
    for (const auto& p : scene["scene_planes"])
      if (p["main"].get<bool>()) main = p["kind"] == "support" && p["objects"].get<int>() == static_cast<int>(scene["objects"].size());
    QVERIFY(main);
  }

  void kitti_cars_get_markers_without_masks() {
    const std::string kitti = test::sharedData("kitti/000008/");
    auto calib = sensors::loadKittiCalib(kitti + "calib.txt");
    QVERIFY2(calib.ok(), calib.error().c_str());
    auto frame = sensors::loadLidarCamera(kitti + "image_2.png", kitti + "velodyne.bin", *calib);
    QVERIFY2(frame.ok(), frame.error().c_str());
    segmentation::TabletopSegmenter segmenter;  // the built-in one: LiDAR scans go to the clusters
    auto result = perception::runPerception(*frame, {}, segmenter, perception::PerceptionOptions{});
    QVERIFY2(result.ok(), result.error().c_str());
    QCOMPARE(result->segmenterName, std::string("tabletop"));
    const std::string dir = std::string(gw::test::scratchDir()) + "/kitti";
    QVERIFY(perception::writePerceptionOutputs(*result, dir).ok());
    const nlohmann::json scene = readJson(dir + "/scene.json");
    QVERIFY(scene.contains("table_plane_base"));
    std::ifstream in(kitti + "label_2.txt");
    std::string line;
    int cars = 0, marked = 0;
    QString missed;
    while (std::getline(in, line)) {
      std::istringstream f(line);
      std::string type;
      double truncated, occluded, alpha, left, top, right, bottom;
      f >> type >> truncated >> occluded >> alpha >> left >> top >> right >> bottom;
      if (type != "Car") continue;
      ++cars;
      bool hit = false;
      for (const auto& o : scene["objects"]) {
        if (o["marker_px"].is_null()) continue;
        const double u = o["marker_px"][0].get<double>(), v = o["marker_px"][1].get<double>();
        hit = hit || (u >= left && u <= right && v >= top && v <= bottom);
      }
      marked += hit ? 1 : 0;
      if (!hit) missed += QString(" [%1 %2 %3 %4]").arg(left).arg(top).arg(right).arg(bottom);
    }
    QCOMPARE(cars, 6);
    QVERIFY2(marked == cars, qPrintable(QString("%1 of %2 cars marked; missed").arg(marked).arg(cars) + missed));
    // Every object's mask has a marker grounded on its own points.
    for (const auto& o : scene["objects"]) QVERIFY(!o["marker_base"].is_null());
    const cv::Mat labels = cv::imread(dir + "/labels.png", cv::IMREAD_UNCHANGED);
    QCOMPARE(labels.type(), CV_16UC1);
    QCOMPARE(labels.cols, 1242);
  }
};

GW_TEST_APPLESS_MAIN(AnyCellOutputsTest)

}  // namespace any_cell_outputs_test

#include "any_cell_outputs_test.moc"
