// The command line on the inputs operators bring: plan, ask and verify given a scene description
// perceive it first (never an empty loop), approve says in one line what it needs; perceive takes a
// ROS camera_info YAML with distortion, KITTI raw calibration, and masks as COCO JSON or a folder
// of PNGs whose names become the objects' names.
#include "support/groundwork_process.h"
#include "support/test_main.h"

#include <QProcess>
#include <QtTest>
#include <nlohmann/json.hpp>

#include <fstream>

namespace scene_input_cli_test {

namespace {

using gw::test::groundwork;
using gw::test::readJson;
using gw::test::Run;
QString data(const char* relative) { return gw::test::dataPath(relative); }
QString tmp(const QString& name) { return gw::test::tmpPath(name); }
QString source(const char* relative) { return gw::test::sourcePath(relative); }
QString mugScene() { return source("resources/samples/mug_scene.json"); }

}  // namespace

class SceneInputCliTest : public QObject {
  Q_OBJECT

 private slots:
  void plan_on_a_scene_description_perceives_it_first() {
    const QString out = tmp("plan");
    const Run r = groundwork({"plan", "--scene", mugScene(), "--task", "pick up the mug and place it 20 cm to the left",
                              "--out", out, "--no-archive"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY2(r.err.contains("is a scene description, perceived it first"), qPrintable(r.err));
    QVERIFY(QFile::exists(out + "/perceived/scene.json"));
    QVERIFY(QFile::exists(out + "/perceived/annotated.png"));
    const auto session = readJson(out + "/session.json");
    QVERIFY(session.is_object());
    const std::string text = session.dump();
    QVERIFY2(text.find("no object has a measured position") == std::string::npos, text.substr(0, 400).c_str());
    QVERIFY2(text.find("\"mug\"") != std::string::npos, text.substr(0, 400).c_str());
    QVERIFY(session.contains("final_plan") && session["final_plan"].is_object());
    QVERIFY(!session["final_plan"]["task_steps"].empty());
  }

  void ask_and_verify_on_a_scene_description_perceive_it_first() {
    const QString answer = tmp("ask.json");
    const Run ask = groundwork({"ask", "--scene", mugScene(), "--task", "pick up the mug", "--out", answer});
    QVERIFY2(ask.exitCode == 0, qPrintable(ask.err));
    QVERIFY(ask.err.contains("perceived it first"));
    const auto asked = readJson(answer);
    QVERIFY(asked["parsed"].is_object());
    QVERIFY(asked["request"].dump().find("mug") != std::string::npos);
    const Run verify = groundwork({"verify", "--plan", answer, "--scene", mugScene(), "--task", "pick up the mug"});
    QVERIFY2(verify.exitCode == 0, qPrintable(verify.err));
    const auto report = nlohmann::json::parse(verify.out.toStdString(), nullptr, false);
    QVERIFY2(report.contains("executability"), qPrintable(verify.out));
  }

  void approve_on_a_scene_description_says_in_one_line_what_it_needs() {
    const QString answer = tmp("approve-ask.json");
    QCOMPARE(groundwork({"ask", "--scene", mugScene(), "--task", "pick up the mug", "--out", answer}).exitCode, 0);
    const Run r = groundwork({"approve", "--plan", answer, "--scene", mugScene(), "--operator", "ana", "--out",
                              tmp("approval.json"), "--no-sign", "--config-dir", tmp("config")});
    QCOMPARE(r.exitCode, 1);
    QCOMPARE(r.err.trimmed().count('\n'), 0);
    QVERIFY2(r.err.contains("is a scene description, not a perceived scene.json: run 'groundwork perceive --scene"),
             qPrintable(r.err));
    QVERIFY(!QFile::exists(tmp("approval.json")));
  }

  void perceive_reads_a_camera_info_yaml_and_undistorts() {
    const QString out = tmp("tum-yaml");
    const Run r = groundwork({"perceive", "--rgb", data("tum/TUM_color.png"), "--depth", data("tum/TUM_depth.png"),
                              "--depth-scale", "5000", "--intrinsics", source("resources/samples/tum_fr1_camera_info.yaml"),
                              "--masks", source("resources/samples/tum_desk_masks.json"), "--out", out});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto scene = readJson(out + "/scene.json");
    QCOMPARE(scene["intrinsics"]["fx"].get<double>(), 517.3);
    QCOMPARE(scene["objects"].size(), size_t(4));
    for (const auto& o : scene["objects"]) QVERIFY2(!o["marker_base"].is_null(), o["name"].dump().c_str());
    QCOMPARE(scene["objects"][3]["name"].get<std::string>(), std::string("blue cup"));
    const Run bad = groundwork({"perceive", "--rgb", data("tum/TUM_color.png"), "--depth", data("tum/TUM_depth.png"),
                                "--depth-scale", "5000", "--intrinsics", data("tum/TUM_color.png") + ".yaml", "--out", out});
    QCOMPARE(bad.exitCode, 1);
  }

  void perceive_reads_kitti_raw_calibration() {
    const QString out = tmp("kitti-raw");
    const Run r = groundwork({"perceive", "--image", data("kitti/000008/image_2.png"), "--lidar",
                              data("kitti/000008/velodyne.bin"), "--kitti-calib", source("resources/samples/kitti_raw"),
                              "--masks", data("kitti/000008/label_2.txt"), "--out", out});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QCOMPARE(readJson(out + "/scene.json")["objects"].size(), size_t(6));
  }

  void perceive_takes_masks_as_coco_json_or_a_folder_and_names_objects_from_them_data() {
    QTest::addColumn<QString>("masks");
    QTest::newRow("COCO JSON") << "coco.json";
    QTest::newRow("folder of PNGs") << "folder";
  }
  void perceive_takes_masks_as_coco_json_or_a_folder_and_names_objects_from_them() {
    QFETCH(QString, masks);
    const QString dir = tmp("masks");
    QCOMPARE(QProcess::execute("python3", {source("tests/segmentation/data/write_coco_masks.py"), dir, "640", "480"}), 0);
    const QString out = tmp("masks-out-" + masks);
    const Run r = groundwork({"perceive", "--pcd", data("pcd/table_scene_mug_stereo_textured.pcd"), "--masks",
                              dir + "/" + masks, "--out", out});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto scene = readJson(out + "/scene.json");
    QCOMPARE(scene["objects"].size(), size_t(3));
    std::vector<std::string> names;
    for (const auto& o : scene["objects"]) names.push_back(o["name"]);
    QCOMPARE(names, (std::vector<std::string>{"mug", "plate", "spoon"}));
    QVERIFY(scene["segmenter"].get<std::string>() == "mask-file");
  }
};

GW_TEST_GUILESS_MAIN(SceneInputCliTest)

}  // namespace scene_input_cli_test

#include "scene_input_cli_test.moc"
