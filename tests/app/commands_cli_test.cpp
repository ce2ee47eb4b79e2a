// The groundwork executable as a user runs it: perceive, register and bench on the shared data,
// and every bad-input case ending with a clear message and the documented exit code.
#include "support/groundwork_process.h"
#include "support/test_main.h"

#include <QtTest>
#include <nlohmann/json.hpp>

#include <Eigen/Core>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace commands_cli_test {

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
    // The outputs agree with each other, read back with OpenCV: each object's mask_pixels and
    // centroid_px are its label's count and mean pixel in labels.png; the pictures are the frame's size.
    std::ifstream in((out + "/scene.json").toStdString());
    const auto scene = nlohmann::json::parse(in);
    const cv::Mat labels = cv::imread((out + "/labels.png").toStdString(), cv::IMREAD_UNCHANGED);
    QCOMPARE(labels.cols, 640);
    QCOMPARE(labels.rows, 480);
    QCOMPARE(cv::imread((out + "/annotated.png").toStdString()).size(), labels.size());
    QCOMPARE(scene["objects"].size(), std::size_t(3));  // the detergent bottle, the milk carton, the bleach
    cv::Mat label32;
    labels.convertTo(label32, CV_32S);
    double maxLabel = 0;
    cv::minMaxLoc(label32, nullptr, &maxLabel);
    QCOMPARE(int(maxLabel), 3);
    for (const auto& o : scene["objects"]) {
      const int label = o["label"].get<int>();
      long n = 0;
      double su = 0, sv = 0;
      for (int v = 0; v < label32.rows; ++v)
        for (int u = 0; u < label32.cols; ++u)
          if (label32.at<int>(v, u) == label) ++n, su += u, sv += v;
      QCOMPARE(o["mask_pixels"].get<long>(), n);
      QVERIFY(std::abs(o["centroid_px"][0].get<double>() - su / n) < 0.01);
      QVERIFY(std::abs(o["centroid_px"][1].get<double>() - sv / n) < 0.01);
    }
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

  // The projection done here by hand from KITTI's documented layout (calib.txt rows P2 3x4,
  // R0_rect 3x3, Tr_velo_to_cam 3x4; velodyne.bin float32 x, y, z, reflectance):
  // [u v w] = P2 * R0_rect * Tr_velo_to_cam * [x y z 1], pixel (u/w, v/w), depth w: the point's z
  // in the colour camera's own frame (P2's last column holds that camera's offset from the
  // rectified reference camera, 2.7 mm along z here). Every point in front of the camera (w > 0)
  // whose nearest pixel is one of the 1242x375 image's (-0.5 <= u < 1241.5, likewise v) is a row,
  // with these numbers.
  void register_writes_every_projected_point() {
    const QString out = tmp("register");
    const Run r = groundwork({"register", "--image", data("kitti/000008/image_2.png"), "--lidar",
                              data("kitti/000008/velodyne.bin"), "--kitti-calib", data("kitti/000008/calib.txt"),
                              "--out", out});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    std::map<std::string, std::vector<double>> calib;
    std::ifstream calibFile(data("kitti/000008/calib.txt").toStdString());
    for (std::string line; std::getline(calibFile, line);) {
      std::istringstream fields(line);
      std::string key;
      fields >> key;
      for (double v; fields >> v;) calib[key.substr(0, key.size() - 1)].push_back(v);
    }
    QCOMPARE(calib["P2"].size(), std::size_t(12));
    QCOMPARE(calib["R0_rect"].size(), std::size_t(9));
    QCOMPARE(calib["Tr_velo_to_cam"].size(), std::size_t(12));
    Eigen::Matrix<double, 3, 4> P2;
    Eigen::Matrix4d R0 = Eigen::Matrix4d::Identity(), Tr = Eigen::Matrix4d::Identity();
    for (int i = 0; i < 12; ++i) P2(i / 4, i % 4) = calib["P2"][std::size_t(i)], Tr(i / 4, i % 4) = calib["Tr_velo_to_cam"][std::size_t(i)];
    for (int i = 0; i < 9; ++i) R0(i / 3, i % 3) = calib["R0_rect"][std::size_t(i)];
    const cv::Mat image = cv::imread(data("kitti/000008/image_2.png").toStdString());
    QCOMPARE(image.cols, 1242);
    QCOMPARE(image.rows, 375);
    std::ifstream bin(data("kitti/000008/velodyne.bin").toStdString(), std::ios::binary | std::ios::ate);
    const std::size_t bytes = std::size_t(bin.tellg());
    QCOMPARE(bytes % 16, std::size_t(0));
    std::vector<float> xyzr(bytes / 4);  // little-endian float32, as this machine stores them
    bin.seekg(0);
    bin.read(reinterpret_cast<char*>(xyzr.data()), std::streamsize(bytes));
    std::map<long, Eigen::Vector3d> expected;  // index -> u, v, depth
    int onTheEdge = 0;                         // within 1e-3 px of the border: either way
    for (std::size_t i = 0; i < bytes / 16; ++i) {
      const Eigen::Vector4d p(xyzr[4 * i], xyzr[4 * i + 1], xyzr[4 * i + 2], 1.0);
      const Eigen::Vector3d uvw = P2 * (R0 * Tr * p);
      if (uvw.z() <= 0) continue;
      const double u = uvw.x() / uvw.z(), v = uvw.y() / uvw.z();
      const bool inside = u >= -0.5 && u < 1241.5 && v >= -0.5 && v < 374.5;
      const bool edge = std::abs(u + 0.5) < 1e-3 || std::abs(u - 1241.5) < 1e-3 || std::abs(v + 0.5) < 1e-3 ||
                        std::abs(v - 374.5) < 1e-3 || uvw.z() < 0.1;  // (and points almost at the lens)
      if (edge) ++onTheEdge;
      else if (inside) expected[long(i)] = Eigen::Vector3d(u, v, uvw.z());
    }
    QFile csv(out + "/projected.csv");
    QVERIFY(csv.open(QIODevice::ReadOnly));
    const QList<QByteArray> lines = csv.readAll().trimmed().split('\n');
    QCOMPARE(lines.first().trimmed(), QByteArray("index,u,v,depth"));
    std::size_t matched = 0;
    for (int k = 1; k < lines.size(); ++k) {
      const QList<QByteArray> f = lines[k].trimmed().split(',');
      QCOMPARE(f.size(), 4);
      const auto it = expected.find(f[0].toLong());
      if (it == expected.end()) continue;  // one of the border points
      const Eigen::Vector3d got(f[1].toDouble(), f[2].toDouble(), f[3].toDouble());
      QVERIFY2(std::abs(got.x() - it->second.x()) < 2e-3 && std::abs(got.y() - it->second.y()) < 2e-3 &&
                   std::abs(got.z() - it->second.z()) < 2e-4,
               lines[k].constData());
      ++matched;
    }
    QCOMPARE(matched, expected.size());
    QVERIFY(lines.size() - 1 <= int(expected.size()) + onTheEdge);
    QVERIFY(expected.size() > 17000);
    QCOMPARE(cv::imread((out + "/overlay.png").toStdString()).size(), image.size());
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
    // By the definitions the README gives: the frame's 640 x 480 pixels, the ratio of the reference's
    // time to the confidence map's, and (one counted run) stages that add up to no more than the frame.
    QCOMPARE(line["pixels"].get<int>(), 640 * 480);
    QCOMPARE(line["ratio"].get<double>(), line["reference_ms"].get<double>() / line["confidence_ms"].get<double>());
    double stages = 0;
    for (const auto& [stage, ms] : line["stages_ms"].items()) {
      QVERIFY2(ms.get<double>() >= 0, stage.c_str());
      stages += ms.get<double>();
    }
    QVERIFY2(stages > 0 && stages <= line["frame_ms"].get<double>() * 1.001, line.dump().c_str());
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
    // The default task, and the overhead as its definition adds it up: the loop's own time plus the
    // request body an HTTP backend would build.
    QCOMPARE(line["task"].get<std::string>(), std::string("pick object_1"));  // the segmenter names the mug object_1
    QVERIFY(line["encode_ms_per_frame"].get<double>() > 0);
    QVERIFY(line["image_bytes"].get<int>() > 1000);
    QVERIFY(std::abs(line["overhead_ms_per_iteration"].get<double>() -
                     (line["loop_ms_per_iteration"].get<double>() + line["request_body_ms_per_iteration"].get<double>())) < 1e-9);
    QCOMPARE(line["threads"].get<int>(), 1);
    QCOMPARE(line["repeats"].get<int>(), 1);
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

GW_TEST_GUILESS_MAIN(CommandsCliTest)

}  // namespace commands_cli_test

#include "commands_cli_test.moc"
