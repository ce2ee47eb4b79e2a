// RGB-D and LiDAR in one frame on the command line: worldgen --lidar --depth-dropout writes the
// test case, perceive fuses it from options and from scene_fused.json (the dropped-out object's
// marker from the LiDAR, within 1.5 cm of its true surface), bench perceive prints the fused frame
// beside each sensor alone, and bad option sets are usage errors naming the problem.
#include "support/groundwork_process.h"
#include "support/test_main.h"

#include <QtTest>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <limits>

namespace fusion_cli_test {

namespace {

using gw::test::groundwork;
using gw::test::readJson;
using gw::test::Run;
QString tmp(const QString& name) { return gw::test::tmpPath(name); }

double distanceToSurface(const nlohmann::json& truthObject, const nlohmann::json& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& q : truthObject["points"]) {
    double d2 = 0;
    for (int i = 0; i < 3; ++i) d2 += std::pow(q[i].get<double>() - p[i].get<double>(), 2);
    best = std::min(best, std::sqrt(d2));
  }
  return best;
}

}  // namespace

class FusionCliTest : public QObject {
  Q_OBJECT

  QString cell_;

 private slots:
  void initTestCase() {
    cell_ = tmp("cell");
    const Run r = groundwork({"worldgen", "--task", "1", "--seed", "7311", "--lidar", "--depth-dropout", "headphone",
                              "--out", cell_});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto summary = nlohmann::json::parse(r.out.toStdString(), nullptr, false);
    QCOMPARE(QString::fromStdString(summary["fused_scene"].get<std::string>()), cell_ + "/scene_fused.json");
    QVERIFY(QFile::exists(cell_ + "/lidar_to_camera.json"));
  }

  void perceive_fuses_from_options_and_from_the_scene_file() {
    const auto truth = readJson(cell_ + "/truth.json");
    QCOMPARE(truth["depth_dropout"], nlohmann::json("headphone"));
    nlohmann::json headphone;
    for (const auto& o : truth["objects"])
      if (o["name"] == "headphone") headphone = o;
    QVERIFY(headphone.is_object());

    const QString fromOptions = tmp("options"), fromScene = tmp("scene"), depthOnly = tmp("depth-only");
    const Run a = groundwork({"perceive", "--rgb", cell_ + "/rgb.png", "--depth", cell_ + "/depth.png", "--depth-scale",
                              "5000", "--intrinsics", "525,525,319.5,239.5", "--lidar", cell_ + "/lidar.bin",
                              "--lidar-to-camera", cell_ + "/lidar_to_camera.json", "--masks", cell_ + "/labels.png",
                              "--out", fromOptions});
    QVERIFY2(a.exitCode == 0, qPrintable(a.err));
    const Run b = groundwork({"perceive", "--scene", cell_ + "/scene_fused.json", "--out", fromScene});
    QVERIFY2(b.exitCode == 0, qPrintable(b.err));
    const Run c = groundwork({"perceive", "--scene", cell_ + "/scene.json", "--out", depthOnly});
    QVERIFY2(c.exitCode == 0, qPrintable(c.err));

    const auto scene = readJson(fromScene + "/scene.json");
    QVERIFY(scene["sensors"]["lidar"].get<int>() > 0);
    QVERIFY(scene["sensors"]["depth"].get<int>() > 100000);
    bool found = false;
    for (const auto& o : scene["objects"]) {
      if (o["name"] != "headphone") continue;
      found = true;
      QVERIFY2(o["marker_base"].is_array(), o.dump().c_str());
      const double d = distanceToSurface(headphone, o["marker_base"]);
      QVERIFY2(d < 0.015, std::to_string(d).c_str());
      QVERIFY(o["marker_sensor"] == "lidar" || o["marker_sensor"] == "lidar_densified");
    }
    QVERIFY(found);
    // The options give the same frame (objects unnamed without the scene file: by label; no
    // camera_to_base either: compared in the camera frame).
    const auto options = readJson(fromOptions + "/scene.json");
    QCOMPARE(options["sensors"], scene["sensors"]);
    const int label = headphone["label"].get<int>();
    for (const auto& o : options["objects"])
      if (o["label"].get<int>() == label)
        for (const auto& s : scene["objects"])
          if (s["label"].get<int>() == label) QCOMPARE(o["marker_camera"], s["marker_camera"]);
    // Without the scan the depth camera gives the headphone no marker, and scene.json has no sensors.
    const auto plain = readJson(depthOnly + "/scene.json");
    QVERIFY(!plain.contains("sensors"));
    for (const auto& o : plain["objects"])
      if (o["name"] == "headphone") QVERIFY(o["marker_base"].is_null());
  }

  void bench_perceive_prints_the_fused_frame_beside_each_sensor() {
    const QString out = tmp("bench.json");
    const Run r = groundwork({"bench", "perceive", "--scene", cell_ + "/scene_fused.json", "--repeats", "2", "--out", out});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto line = readJson(out);
    const auto& f = line["fusion"];
    QVERIFY2(f.is_object(), line.dump().substr(0, 400).c_str());
    for (const char* key : {"fused_frame_ms", "fuse_ms", "rgbd_only_frame_ms", "lidar_only_frame_ms"})
      QVERIFY2(f[key].get<double>() > 0, key);
    QCOMPARE(f["fused_frame_ms"].get<double>(), f["fuse_ms"].get<double>() + line["frame_ms"].get<double>());
    QCOMPARE(f["scan_points"].get<int>(), 128000);
    QVERIFY(f["objects_with_marker"]["fused"].get<int>() > f["objects_with_marker"]["rgbd_only"].get<int>());
  }

  void bad_option_sets_are_usage_errors() {
    const QStringList rgbd = {"perceive", "--rgb", cell_ + "/rgb.png", "--depth", cell_ + "/depth.png", "--depth-scale",
                              "5000", "--intrinsics", "525,525,319.5,239.5", "--out", tmp("bad")};
    Run r = groundwork(rgbd + QStringList{"--lidar", cell_ + "/lidar.bin"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("--lidar-to-camera"), qPrintable(r.err));
    r = groundwork(rgbd + QStringList{"--lidar-to-camera", cell_ + "/lidar_to_camera.json"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("goes with --lidar"), qPrintable(r.err));
    // An extrinsic file that is not one names the file.
    const QString broken = tmp("broken.json");
    std::ofstream(broken.toStdString()) << "{\"lidar_to_camera\": \"no\"}";
    r = groundwork(rgbd + QStringList{"--lidar", cell_ + "/lidar.bin", "--lidar-to-camera", broken});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains(broken), qPrintable(r.err));
    // The rgbd-lidar format tells the extrinsic by its name: each option names its kind of file.
    r = groundwork(rgbd + QStringList{"--lidar", cell_ + "/lidar.bin", "--kitti-calib", cell_ + "/lidar_to_camera.json"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("--kitti-calib") && r.err.contains("--lidar-to-camera"), qPrintable(r.err));
    r = groundwork(rgbd + QStringList{"--lidar", cell_ + "/lidar.bin", "--lidar-to-camera", cell_ + "/calib.txt"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("JSON file"), qPrintable(r.err));
    // A scan that is not there is named.
    r = groundwork(rgbd + QStringList{"--lidar", cell_ + "/no_such.bin", "--lidar-to-camera", cell_ + "/lidar_to_camera.json"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains(cell_ + "/no_such.bin"), qPrintable(r.err));
    r = groundwork({"worldgen", "--task", "1", "--depth-dropout", "headphone", "--out", tmp("nolidar")});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("needs --lidar"), qPrintable(r.err));
    r = groundwork({"worldgen", "--task", "1", "--lidar", "--depth-dropout", "teapot", "--out", tmp("teapot")});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("teapot") && r.err.contains("headphone"), qPrintable(r.err));
  }
};

GW_TEST_GUILESS_MAIN(FusionCliTest)

}  // namespace fusion_cli_test

#include "fusion_cli_test.moc"
