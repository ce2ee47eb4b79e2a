// The groundwork executable as a user runs it: perceive, register and bench on the shared data,
// and every bad-input case ending with a clear message and the documented exit code.
#include "support/groundwork_process.h"

#include <QtTest>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace {

using gw::test::groundwork;
using gw::test::Run;
QString data(const char* relative) { return gw::test::dataPath(relative); }
QString tmp(const QString& name) { return gw::test::tmpPath(name); }

}  // namespace

class CommandsCliTest : public QObject {
  Q_OBJECT

 private slots:
  void perceive_on_a_pcd_writes_the_four_outputs() {
    const QString out = tmp("milk");
    const Run r = groundwork({"perceive", "--pcd", data("pcd/milk_cartoon_all_small_clorox.pcd"), "--out", out});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    for (const char* f : {"annotated.png", "confidence.png", "scene.json", "labels.png", "cloud_base.pcd"})
      QVERIFY2(QFile::exists(out + "/" + f), f);
    QVERIFY(r.out.contains(out + "/scene.json"));
  }

  void perceive_on_kitti_with_labels_grounds_every_car() {
    const QString out = tmp("kitti");
    const Run r = groundwork({"perceive", "--image", data("kitti/000008/image_2.png"), "--lidar",
                              data("kitti/000008/velodyne.bin"), "--kitti-calib", data("kitti/000008/calib.txt"),
                              "--masks", data("kitti/000008/label_2.txt"), "--out", out});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    std::ifstream in((out + "/scene.json").toStdString());
    const auto scene = nlohmann::json::parse(in);
    QCOMPARE(scene["objects"].size(), size_t(6));
    for (const auto& o : scene["objects"]) QVERIFY(!o["marker_base"].is_null());
  }

  void perceive_on_kitti_without_masks_clusters_the_scan() {
    const QString out = tmp("kitti-clusters");
    const Run r = groundwork({"perceive", "--image", data("kitti/000008/image_2.png"), "--lidar",
                              data("kitti/000008/velodyne.bin"), "--kitti-calib", data("kitti/000008/calib.txt"),
                              "--out", out});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    std::ifstream in((out + "/scene.json").toStdString());
    const auto scene = nlohmann::json::parse(in);
    QVERIFY(scene["objects"].size() >= 6);
    QVERIFY(QFile::exists(out + "/labels.png"));
  }

  void register_writes_every_projected_point() {
    const QString out = tmp("register");
    const Run r = groundwork({"register", "--image", data("kitti/000008/image_2.png"), "--lidar",
                              data("kitti/000008/velodyne.bin"), "--kitti-calib", data("kitti/000008/calib.txt"),
                              "--out", out});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QFile csv(out + "/projected.csv");
    QVERIFY(csv.open(QIODevice::ReadOnly));
    const QList<QByteArray> lines = csv.readAll().trimmed().split('\n');
    QCOMPARE(lines.first().trimmed(), QByteArray("index,u,v,depth"));
    QVERIFY(lines.size() > 17000);
    QVERIFY(QFile::exists(out + "/overlay.png"));
  }

  void bench_prints_one_json_line_with_the_figures() {
    const QString file = tmp("bench_perceive.json");
    const Run r = groundwork({"bench", "perceive", "--pcd", data("pcd/table_scene_mug_stereo_textured.pcd"),
                              "--repeats", "1", "--out", file});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto line = nlohmann::json::parse(r.out.trimmed().toStdString());
    for (const char* key : {"frame_ms", "stages_ms", "confidence_ms", "reference_ms", "ratio", "max_abs_diff", "objects",
                            "fast_ms", "segmentation_ms"})  // the last two: the earlier names, kept
      QVERIFY2(line.contains(key), key);
    for (const char* stage : {"segmentation", "confidence", "markers", "render", "cloud"})
      QVERIFY2(line["stages_ms"].contains(stage), stage);
    QCOMPARE(line["fast_ms"], line["confidence_ms"]);
    QCOMPARE(line["segmentation_ms"], line["stages_ms"]["segmentation"]);
    QCOMPARE(line["objects"].get<int>(), 1);
    QVERIFY(line["max_abs_diff"].get<double>() <= 1e-5);
    std::ifstream written(file.toStdString());
    QVERIFY2(written.good(), qPrintable(file));
    QCOMPARE(nlohmann::json::parse(written), line);
  }

  void bench_loop_runs_every_requested_round() {
    const QString file = tmp("bench_loop.json");
    const Run r = groundwork({"bench", "loop", "--pcd", data("pcd/table_scene_mug_stereo_textured.pcd"),
                              "--iterations", "3", "--repeats", "1", "--image-format", "jpeg", "--out", file});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto line = nlohmann::json::parse(r.out.trimmed().toStdString());
    QCOMPARE(line["iterations_requested"].get<int>(), 3);
    QCOMPARE(line["iterations"].get<int>(), 3);
    QCOMPARE(line["image_format"].get<std::string>(), std::string("jpeg"));
    for (const char* key : {"encode_ms_per_frame", "loop_ms_per_iteration", "overhead_ms_per_iteration", "task"})
      QVERIFY2(line.contains(key), key);
  }

  void bad_input_fails_with_a_message_data() {
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<int>("exitCode");
    QTest::addColumn<QString>("message");
    const QString out = tmp("bad");
    QTest::newRow("no input") << QStringList{"perceive", "--out", out} << 2 << "exactly one input";
    QTest::newRow("two inputs") << QStringList{"perceive", "--pcd", "a.pcd", "--scene", "s.json", "--out", out} << 2 << "exactly one input";
    QTest::newRow("no --out") << QStringList{"perceive", "--pcd", data("pcd/table_scene_mug_stereo_textured.pcd")} << 2 << "--out";
    QTest::newRow("missing pcd") << QStringList{"perceive", "--pcd", "/nonexistent/x.pcd", "--out", out} << 1 << "/nonexistent/x.pcd: no such file";
    QTest::newRow("bad weights") << QStringList{"perceive", "--pcd", "x.pcd", "--weights", "1,2", "--out", out} << 2 << "weights";
    QTest::newRow("rgb without scale") << QStringList{"perceive", "--rgb", data("tum/TUM_color.png"), "--depth", data("tum/TUM_depth.png"), "--out", out} << 2 << "--depth-scale";
    QTest::newRow("workspace of five numbers") << QStringList{"perceive", "--pcd", data("pcd/table_scene_mug_stereo_textured.pcd"), "--workspace", "0,0,0,1,1", "--out", out} << 2 << "--workspace";
    QTest::newRow("unknown command") << QStringList{"percieve"} << 2 << "unknown command";
    // Without --pcd, bench perceive takes the bundled sample's frame (headless_libraries_test and
    // install_tree_test run it so); an empty one is refused.
    QTest::newRow("bench with an empty pcd") << QStringList{"bench", "perceive", "--pcd", ""} << 2 << "--pcd";
    // Numbers are parsed whole and in the C locale, and each refusal names its option.
    const QString mug = data("pcd/table_scene_mug_stereo_textured.pcd");
    QTest::newRow("fractional repeats") << QStringList{"bench", "loop", "--repeats", "1.5"} << 2
                                        << "--repeats: expected a whole number from 1 to 100, got '1.5'";
    QTest::newRow("frames with a unit") << QStringList{"bench", "view", "--frames", "60f"} << 2 << "--frames: expected a whole number";
    QTest::newRow("size not WxH") << QStringList{"bench", "view", "--size", "640x"} << 2 << "--size: expected WIDTHxHEIGHT";
    QTest::newRow("infinite max depth") << QStringList{"perceive", "--pcd", mug, "--max-depth", "inf", "--out", out} << 2
                                        << "--max-depth: expected a number from 0.01 to 1000, got 'inf'";
    QTest::newRow("decimal comma") << QStringList{"perceive", "--pcd", mug, "--max-depth", "2,5", "--out", out} << 2 << "--max-depth";
    QTest::newRow("zero repeats") << QStringList{"bench", "perceive", "--pcd", mug, "--repeats", "0"} << 2
                                  << "--repeats: expected a whole number from 1 to 1000, got '0'";
    QTest::newRow("negative augment") << QStringList{"export-slm-dataset", "--out", out, "--augment", "-1"} << 2 << "--augment";
  }
  void bad_input_fails_with_a_message() {
    QFETCH(QStringList, args);
    QFETCH(int, exitCode);
    QFETCH(QString, message);
    const Run r = groundwork(args);
    QCOMPARE(r.exitCode, exitCode);
    QVERIFY2(r.err.contains(message), qPrintable(r.err));
  }

  void truncated_pcd_is_reported_not_crashed_on() {
    const QString bad = tmp("truncated.pcd");
    {
      std::ifstream in(data("pcd/table_scene_mug_stereo_textured.pcd").toStdString(), std::ios::binary);
      std::string head(5000, '\0');
      in.read(head.data(), static_cast<std::streamsize>(head.size()));
      std::ofstream(bad.toStdString(), std::ios::binary) << head;
    }
    const Run r = groundwork({"perceive", "--pcd", bad, "--out", tmp("t")});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains(bad), qPrintable(r.err));
  }
};

QTEST_GUILESS_MAIN(CommandsCliTest)
#include "commands_cli_test.moc"
