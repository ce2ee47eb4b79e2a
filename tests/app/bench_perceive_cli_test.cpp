// `groundwork bench perceive` on any input perceive opens: the TUM desk pair (a room-scale frame,
// not a PCD) gives the same objects as `groundwork perceive` of the same files writes in its
// scene.json; a LiDAR scan with --peers is refused with the reason; without an input it times the
// bundled sample; two inputs are refused naming them.
#include "support/groundwork_process.h"
#include "support/test_main.h"

#include <QtTest>
#include <nlohmann/json.hpp>

#include <fstream>

namespace bench_perceive_cli_test {

namespace {

using gw::test::groundwork;
using gw::test::Run;
QString data(const char* relative) { return gw::test::dataPath(relative); }

QStringList tumDesk() {
  return {"--rgb", data("tum/TUM_color.png"), "--depth", data("tum/TUM_depth.png"), "--depth-scale", "5000",
          "--intrinsics", "525,525,319.5,239.5"};
}

}  // namespace

class BenchPerceiveCliTest : public QObject {
  Q_OBJECT

 private slots:
  void an_rgbd_pair_is_timed_with_the_objects_perceive_finds() {
    const QString out = gw::test::tmpPath("bench_tum.json");
    const Run r = groundwork(QStringList{"bench", "perceive"} + tumDesk() + QStringList{"--repeats", "1", "--out", out}, 240000);
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto line = nlohmann::json::parse(r.out.trimmed().toStdString(), nullptr, false);
    QVERIFY2(line.is_object(), qPrintable(r.out));
    QVERIFY(line["input"].get<std::string>().find("TUM_color.png") != std::string::npos);
    QVERIFY(line["frame_ms"].get<double>() > 0);
    QCOMPARE(line["pixels"].get<int>(), 640 * 480);

    const QString dir = gw::test::tmpPath("perceived_tum");
    const Run perceived = groundwork(QStringList{"perceive"} + tumDesk() + QStringList{"--out", dir});
    QVERIFY2(perceived.exitCode == 0, qPrintable(perceived.err));
    std::ifstream in((dir + "/scene.json").toStdString());
    const auto scene = nlohmann::json::parse(in, nullptr, false);
    QVERIFY(scene.is_object());
    QCOMPARE(line["objects"].get<size_t>(), scene["objects"].size());
    QVERIFY(scene["objects"].size() >= 2);
  }

  void peers_refuse_a_lidar_scan_with_the_reason() {
    const Run r = groundwork({"bench", "perceive", "--lidar", data("kitti/000008/velodyne.bin"), "--kitti-calib",
                              data("kitti/000008/calib.txt"), "--image", data("kitti/000008/image_2.png"), "--peers",
                              "--out", gw::test::tmpPath("bench_kitti.json")});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("LiDAR scan"), qPrintable(r.err));
  }

  void without_an_input_the_bundled_sample_is_timed() {
    const Run r = groundwork({"bench", "perceive", "--repeats", "1", "--out", gw::test::tmpPath("bench_sample.json")}, 240000);
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto line = nlohmann::json::parse(r.out.trimmed().toStdString(), nullptr, false);
    QVERIFY2(line.is_object(), qPrintable(r.out));
    QVERIFY(line["input"].get<std::string>().find("table_scene_mug_stereo_textured.pcd") != std::string::npos);
    QCOMPARE(line["objects"].get<int>(), 1);  // the mug
  }

  void two_inputs_are_refused_naming_the_forms() {
    const Run r = groundwork({"bench", "perceive", "--pcd", data("pcd/table_scene_mug_stereo_textured.pcd"), "--scene",
                              gw::test::sourcePath("resources/samples/mug_scene.json"), "--out",
                              gw::test::tmpPath("bench_two.json")});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("--pcd") && r.err.contains("--scene"), qPrintable(r.err));
  }
};

GW_TEST_APPLESS_MAIN(BenchPerceiveCliTest)

}  // namespace bench_perceive_cli_test

#include "bench_perceive_cli_test.moc"
