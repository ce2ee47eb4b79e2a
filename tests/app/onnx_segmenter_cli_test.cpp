// `groundwork perceive --segmenter onnx:MODEL.onnx[:CLASSES.txt]` end to end, as a user runs it:
// an RGB-D pair of coloured squares standing 10 cm in front of a wall, segmented by the generated
// YOLOv8-seg-layout network (tests/segmentation/data/make_yolo_seg_onnx.py), gives one marker per
// square named from the classes file, at the squares' depth; a missing model, a network of another
// layout and --masks beside --segmenter are refused with messages naming them.
#include "support/groundwork_process.h"
#include "support/test_main.h"

#include <QFile>
#include <QProcess>
#include <QtTest>
#include <nlohmann/json.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <fstream>

namespace onnx_segmenter_cli_test {

namespace {

using gw::test::groundwork;
using gw::test::readJson;
using gw::test::Run;
QString tmp(const QString& name) { return gw::test::tmpPath(name); }

QStringList rgbdArgs() {
  return {"perceive", "--rgb", tmp("rgb.png"), "--depth", tmp("depth.png"), "--depth-scale", "1000",
          "--intrinsics", "525,525,319.5,239.5"};
}

// Debian's python3 has python3-onnx; a python3 earlier on PATH (pyenv, venv) may not.
QString python() { return QFile::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3"; }

}  // namespace

class OnnxSegmenterCliTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    std::filesystem::create_directories(tmp("net").toStdString());
    QProcess gen;
    gen.start(python(), {gw::test::sourcePath("tests/segmentation/data/make_yolo_seg_onnx.py"), tmp("net")});
    QVERIFY(gen.waitForFinished(120000));
    QVERIFY2(gen.exitCode() == 0, gen.readAllStandardError().constData());  // needs python3-onnx (install-deps.sh)
    // 640x480: a grey wall 1 m away, a red, a green and a blue square 0.9 m away; each lies in
    // one cell of the network's grid (scaled 4x from its 160x120 layout, see the generator)
    cv::Mat rgb(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
    cv::Mat depth(480, 640, CV_16U, cv::Scalar(1000));
    const std::pair<cv::Scalar, cv::Rect> squares[] = {
        {{0, 0, 255}, {180, 100, 120, 120}}, {{0, 255, 0}, {340, 260, 120, 120}}, {{255, 0, 0}, {20, 260, 120, 120}}};
    for (const auto& [colour, rect] : squares) {
      cv::rectangle(rgb, rect, colour, cv::FILLED);
      depth(rect).setTo(900);
    }
    QVERIFY(cv::imwrite(tmp("rgb.png").toStdString(), rgb));
    QVERIFY(cv::imwrite(tmp("depth.png").toStdString(), depth));
  }

  void perceive_with_a_network_gives_a_marker_per_object_named_by_its_class() {
    const QString out = tmp("perceived");
    const Run r = groundwork(rgbdArgs() << "--segmenter" << "onnx:" + tmp("net/seg.onnx") + ":" + tmp("net/classes.txt")
                                        << "--out" << out);
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY2(r.out.contains("segmenter onnx"), qPrintable(r.out));
    for (const char* name : {"red block", "green block", "blue block"}) QVERIFY2(r.out.contains(name), qPrintable(r.out));
    const auto scene = readJson(out + "/scene.json");
    QVERIFY(scene.is_object());
    QCOMPARE(scene["segmenter"].get<std::string>(), std::string("onnx"));
    QCOMPARE(scene["objects"].size(), size_t(3));
    const std::vector<std::string> leftToRight{"blue block", "red block", "green block"};
    for (size_t k = 0; k < 3; ++k) {
      const auto& o = scene["objects"][k];
      QCOMPARE(o["name"].get<std::string>(), leftToRight[k]);
      QVERIFY2(o["marker_base"].is_array(), o.dump().c_str());
      QVERIFY2(std::abs(o["marker_camera"][2].get<double>() - 0.9) < 0.01, o.dump().c_str());  // on the square
      QVERIFY(o["confidence"].get<double>() > 0);
      const int pixels = o["mask_pixels"].get<int>();
      QVERIFY2(pixels > 13000 && pixels < 16500, qPrintable(QString::number(pixels)));  // 120 x 120 = 14400
    }
    QVERIFY(QFile::exists(out + "/annotated.png"));
  }

  void a_missing_model_and_a_network_of_another_layout_are_named() {
    const Run missing = groundwork(rgbdArgs() << "--segmenter" << "onnx:" + tmp("none/yolov8n-seg.onnx") << "--out" << tmp("x"));
    QCOMPARE(missing.exitCode, 1);
    QVERIFY2(missing.err.contains(tmp("none/yolov8n-seg.onnx") + ": no such file"), qPrintable(missing.err));

    const Run detect = groundwork(rgbdArgs() << "--segmenter" << "onnx:" + tmp("net/detect_only.onnx") << "--out" << tmp("x"));
    QCOMPARE(detect.exitCode, 1);
    QVERIFY2(detect.err.contains("not a YOLOv8-seg network"), qPrintable(detect.err));
    QVERIFY2(detect.err.contains("expected YOLOv8-seg's layout"), qPrintable(detect.err));
    QVERIFY2(detect.err.contains("output0 [1, 39, 32]"), qPrintable(detect.err));

    const Run unknown = groundwork(rgbdArgs() << "--segmenter" << "maskrcnn" << "--out" << tmp("x"));
    QCOMPARE(unknown.exitCode, 1);
    QVERIFY2(unknown.err.contains("--segmenter: expected onnx:MODEL.onnx[:CLASSES.txt], got 'maskrcnn'"), qPrintable(unknown.err));
  }

  void verify_perceives_a_scene_description_with_the_network_first() {
    // the RGB-D pair as a scene description, whose objects the network names
    std::ofstream(tmp("squares.json").toStdString()) << R"({"input": {"rgb": "rgb.png", "depth": "depth.png",
        "depth_scale": 1000, "intrinsics": [525, 525, 319.5, 239.5]}})";
    std::ofstream(tmp("plan.json").toStdString()) << R"json({"task_steps": [
        {"step_id": "1", "action": "move_to([-0.14, -0.14, 0.8])"}]})json";
    const QStringList verify{"verify", "--plan", tmp("plan.json"), "--scene", tmp("squares.json"), "--task",
                             "touch the red block", "--arm", "none"};
    const Run r = groundwork(QStringList(verify) << "--segmenter" << "onnx:" + tmp("net/seg.onnx") + ":" + tmp("net/classes.txt"));
    QVERIFY2(r.err.contains("is a scene description, perceived it first") && r.err.contains("(3 objects)"), qPrintable(r.err));
    QVERIFY2(r.exitCode == 0 || r.exitCode == 1, qPrintable(r.err));  // the report, whatever it finds
    const auto report = nlohmann::json::parse(r.out.toStdString(), nullptr, false);
    QVERIFY2(report.is_object(), qPrintable(r.out));

    // a perceived scene.json has nothing left to segment
    const Run perceived = groundwork({"verify", "--plan", tmp("plan.json"), "--scene", tmp("perceived/scene.json"), "--task",
                                      "touch the red block", "--segmenter", "onnx:" + tmp("net/seg.onnx")});
    QCOMPARE(perceived.exitCode, 1);
    QVERIFY2(perceived.err.contains("is a perceived scene.json, not a scene description to segment"), qPrintable(perceived.err));
  }

  void masks_beside_a_segmenter_is_a_usage_error() {
    const Run both = groundwork(rgbdArgs() << "--masks" << tmp("rgb.png") << "--segmenter" << "onnx:" + tmp("net/seg.onnx")
                                           << "--out" << tmp("x"));
    QCOMPARE(both.exitCode, 2);
    QVERIFY2(both.err.contains("give --masks or --segmenter, not both"), qPrintable(both.err));
    const Run help = groundwork({"perceive", "--help"});
    QCOMPARE(help.exitCode, 0);
    QVERIFY(help.out.contains("--segmenter <S>"));
    QVERIFY(help.out.contains("onnx:MODEL.onnx[:CLASSES.txt]"));
  }
};

GW_TEST_APPLESS_MAIN(OnnxSegmenterCliTest)

}  // namespace onnx_segmenter_cli_test

#include "onnx_segmenter_cli_test.moc"
