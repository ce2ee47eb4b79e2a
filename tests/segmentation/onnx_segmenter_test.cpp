// The YOLOv8-seg network segmenter on a generated network whose outputs are known
// (data/make_yolo_seg_onnx.py, built with python3-onnx: a red, green or blue square inside one
// 32x32 cell of its 128x128 input is one detection with the cell as its box and the square as its
// mask, each with a weaker shifted duplicate that NMS must remove): boxes, classes, scores and
// masks come back through the letterbox in frame pixels; objects are named from the classes file;
// networks of another layout, missing or broken model files and wrong class files are refused
// with messages that say what was expected and what was found.
#include "document/input_source.h"
#include "segmentation/onnx_segmenter.h"
#include "support/scratch.h"
#include "support/synthetic_frames.h"
#include "support/test_main.h"

#include <QFile>
#include <QProcess>
#include <QtTest>

#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <fstream>

namespace onnx_segmenter_test {

namespace {

using gw::segmentation::NetworkInstance;
using gw::segmentation::OnnxSegmenter;

std::string dir() { return gw::test::scratchRoot() + "/onnx_segmenter"; }
std::string path(const char* name) { return dir() + "/" + name; }

// The squares of the known image, in frame pixels of a (160 s) x (120 s) frame: letterboxed to
// 128x128 (scale 0.8 / s, 16 px of grey above and below), each lies inside one cell of the
// network's grid, whose box in the frame is (40 s) wide and high.
struct Square {
  const char* name;
  cv::Scalar bgr;
  cv::Rect rect;  // at s = 1
  cv::Rect cell;  // the network's box for it, at s = 1
};
const Square kRed{"red block", {0, 0, 255}, {45, 25, 30, 30}, {40, 20, 40, 40}};
const Square kGreen{"green block", {0, 255, 0}, {85, 65, 30, 30}, {80, 60, 40, 40}};
const Square kBlue{"blue block", {255, 0, 0}, {5, 65, 30, 30}, {0, 60, 40, 40}};
const Square kSecondRed{"red block", {0, 0, 255}, {125, 65, 30, 30}, {120, 60, 40, 40}};

cv::Rect scaled(const cv::Rect& r, int s) { return {r.x * s, r.y * s, r.width * s, r.height * s}; }

gw::Frame frameWith(const std::vector<Square>& squares, int s = 1) {
  gw::Frame f = gw::test::syntheticFrame(160 * s, 120 * s, [](int, int) { return 1.0; });
  f.bgr.setTo(cv::Scalar(128, 128, 128));
  for (const auto& q : squares) cv::rectangle(f.bgr, scaled(q.rect, s), q.bgr, cv::FILLED);
  f.source = "squares.png";
  return f;
}

double iou(const cv::Mat& a, const cv::Mat& b) {
  return double(cv::countNonZero(a & b)) / std::max(1, cv::countNonZero(a | b));
}

// An instance's mask as a frame-size 0/255 image.
cv::Mat frameMask(const NetworkInstance& inst, cv::Size size) {
  cv::Mat m = cv::Mat::zeros(size, CV_8U);
  inst.mask.copyTo(m(inst.box));
  return m;
}

cv::Mat truthMask(const Square& q, int s, cv::Size size) {
  cv::Mat m = cv::Mat::zeros(size, CV_8U);
  m(scaled(q.rect, s)).setTo(255);
  return m;
}

std::unique_ptr<OnnxSegmenter> open(const std::string& model, const std::string& classes = "") {
  auto s = OnnxSegmenter::open({model, classes});
  if (!s) qWarning("%s", s.error().c_str());
  return s ? std::move(s).value() : nullptr;
}

std::string openError(const std::string& model, const std::string& classes = "") {
  auto s = OnnxSegmenter::open({model, classes});
  return s ? std::string("(opened)") : s.error();
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Debian's python3 has python3-onnx; a python3 earlier on PATH (pyenv, venv) may not.
QString python() { return QFile::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3"; }

}  // namespace

class OnnxSegmenterTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    std::filesystem::remove_all(dir());
    std::filesystem::create_directories(dir());
    QProcess gen;
    gen.start(python(), {QString(GW_SOURCE_DIR) + "/tests/segmentation/data/make_yolo_seg_onnx.py", QString::fromStdString(dir())});
    QVERIFY(gen.waitForFinished(120000));
    QVERIFY2(gen.exitCode() == 0, gen.readAllStandardError().constData());  // needs python3-onnx (install-deps.sh)
  }

  void the_network_input_size_and_classes_are_read_from_the_files() {
    auto s = open(path("seg.onnx"), path("classes.txt"));
    QVERIFY(s);
    QCOMPARE(s->inputSize(), cv::Size(128, 128));  // declared in the ONNX graph
    QCOMPARE(s->classCount(), 3);
    QCOMPARE(s->classNames(), (std::vector<std::string>{"red block", "green block", "blue block"}));
    QCOMPARE(s->name(), std::string("onnx"));
  }

  void a_known_image_gives_its_boxes_classes_scores_and_masks() {
    auto s = open(path("seg.onnx"), path("classes.txt"));
    QVERIFY(s);
    for (int scale : {1, 4}) {  // 160x120 and 640x480: the letterbox scales 0.8 and 0.2
      const gw::Frame f = frameWith({kRed, kGreen, kBlue}, scale);
      auto found = s->detect(f.bgr);
      QVERIFY2(found, found ? "" : found.error().c_str());
      // three cells above the threshold, each also seen shifted with 0.9 of its score: NMS
      // keeps the three originals, best first
      QCOMPARE(found->size(), size_t(3));
      for (size_t i = 1; i < found->size(); ++i) QVERIFY((*found)[i - 1].score >= (*found)[i].score);
      for (const Square* q : {&kRed, &kGreen, &kBlue}) {
        const auto it = std::find_if(found->begin(), found->end(), [&](const NetworkInstance& n) { return n.className == q->name; });
        QVERIFY2(it != found->end(), q->name);
        QCOMPARE(it->classId, int(q == &kRed ? 0 : q == &kGreen ? 1 : 2));
        // the cell, mapped back through the letterbox (not the duplicate 4 input px to the right)
        const cv::Rect cell = scaled(q->cell, scale);
        QVERIFY2(std::abs(it->box.x - cell.x) <= 1 && std::abs(it->box.y - cell.y) <= 1 &&
                     std::abs(it->box.width - cell.width) <= 1 && std::abs(it->box.height - cell.height) <= 1,
                 qPrintable(QString("%1: box %2,%3 %4x%5").arg(q->name).arg(it->box.x).arg(it->box.y).arg(it->box.width).arg(it->box.height)));
        // score: the cell's mean of its colour minus half the others': 0.5625 for a 24x24 square
        // of pure colour on grey 128 in a 32x32 cell (resampling blurs its edge a little)
        QVERIFY2(it->score > 0.53f && it->score < 0.60f, qPrintable(QString::number(it->score)));
        QCOMPARE(it->mask.size(), it->box.size());
        const double overlap = iou(frameMask(*it, f.bgr.size()), truthMask(*q, scale, f.bgr.size()));
        QVERIFY2(overlap > 0.85, qPrintable(QString("%1 at scale %2: mask IoU %3").arg(q->name).arg(scale).arg(overlap)));
      }
    }
  }

  void segment_names_objects_left_to_right_and_numbers_a_class_found_twice() {
    auto s = open(path("seg.onnx"), path("classes.txt"));
    QVERIFY(s);
    const gw::Frame f = frameWith({kRed, kGreen, kBlue, kSecondRed});
    auto seg = s->segment(f);
    QVERIFY2(seg, seg ? "" : seg.error().c_str());
    QCOMPARE(seg->labels.type(), CV_32S);
    QCOMPARE(seg->labels.size(), f.bgr.size());
    QCOMPARE(seg->objects.size(), size_t(4));
    const std::vector<std::pair<std::string, const Square*>> expected{
        {"blue block", &kBlue}, {"red block_1", &kRed}, {"green block", &kGreen}, {"red block_2", &kSecondRed}};
    for (size_t k = 0; k < expected.size(); ++k) {
      QCOMPARE(seg->objects[k].label, int(k) + 1);
      QCOMPARE(seg->objects[k].name, expected[k].first);
      const double overlap = iou(seg->labels == int(k) + 1, truthMask(*expected[k].second, 1, f.bgr.size()));
      QVERIFY2(overlap > 0.85, qPrintable(QString::fromStdString(expected[k].first) + QString(" IoU %1").arg(overlap)));
    }
    QVERIFY(!seg->tablePlaneCamera);
    // the grey background belongs to no object
    QCOMPARE(seg->labels.at<int>(5, 80), 0);
  }

  void a_scene_files_object_names_set_fragile() {
    gw::segmentation::ObjectNaming naming;
    naming.known = {{1, "red block", true}, {2, "blue block_7", true}, {3, "green block", false}};
    auto s = OnnxSegmenter::open({path("seg.onnx"), path("classes.txt")}, naming);
    QVERIFY2(s, s ? "" : s.error().c_str());
    auto seg = (*s)->segment(frameWith({kRed, kGreen, kBlue, kSecondRed}));
    QVERIFY2(seg, seg ? "" : seg.error().c_str());
    QCOMPARE(seg->objects.size(), size_t(4));
    QCOMPARE(seg->objects[0].fragile, false);  // blue block: no name matches
    QCOMPARE(seg->objects[1].fragile, true);   // red block_1, by its class
    QCOMPARE(seg->objects[2].fragile, false);  // green block
    QCOMPARE(seg->objects[3].fragile, true);   // red block_2
  }

  void without_a_classes_file_classes_are_numbered() {
    auto s = open(path("seg.onnx"));
    QVERIFY(s);
    auto seg = s->segment(frameWith({kGreen}));
    QVERIFY2(seg, seg ? "" : seg.error().c_str());
    QCOMPARE(seg->objects.size(), size_t(1));
    QCOMPARE(seg->objects[0].name, std::string("class_1"));
  }

  void an_image_without_objects_is_an_error_not_an_empty_scene() {
    auto s = open(path("seg.onnx"), path("classes.txt"));
    QVERIFY(s);
    auto seg = s->segment(frameWith({}));
    QVERIFY(!seg);
    QVERIFY2(contains(seg.error(), "found no object with a score of at least 0.25"), seg.error().c_str());
    QVERIFY2(contains(seg.error(), "seg.onnx"), seg.error().c_str());
    gw::Frame none = frameWith({kRed});
    none.bgr = cv::Mat();
    auto noColour = s->segment(none);
    QVERIFY(!noColour);
    QVERIFY2(contains(noColour.error(), "no colour image"), noColour.error().c_str());
  }

  void a_network_of_another_layout_is_refused_with_what_was_expected_and_found() {
    const std::string detectOnly = openError(path("detect_only.onnx"));
    QVERIFY2(contains(detectOnly, path("detect_only.onnx") + ": not a YOLOv8-seg network"), detectOnly.c_str());
    QVERIFY2(contains(detectOnly, "output0 [1, 4+nc+nm, N]"), detectOnly.c_str());
    QVERIFY2(contains(detectOnly, "output1 [1, nm, mh, mw]"), detectOnly.c_str());
    QVERIFY2(contains(detectOnly, "it has 1 output: output0 [1, 39, 32]"), detectOnly.c_str());

    const std::string few = openError(path("few_channels.onnx"));
    QVERIFY2(contains(few, "20 values per candidate leave no class scores"), few.c_str());
    QVERIFY2(contains(few, "output0 [1, 20, 16], output1 [1, 32, 32, 32]"), few.c_str());

    const std::string huge = openError(path("huge_input.onnx"));
    QVERIFY2(contains(huge, "its input images is 100000 x 100000 pixels, more than 8192 a side"), huge.c_str());
  }

  void missing_broken_and_mismatched_files_are_named() {
    const std::string missing = openError(dir() + "/nowhere/yolov8n-seg.onnx");
    QVERIFY2(contains(missing, dir() + "/nowhere/yolov8n-seg.onnx: no such file"), missing.c_str());

    std::ofstream(path("garbage.onnx")) << "this is not a protobuf, let alone an ONNX model\n";
    const std::string garbage = openError(path("garbage.onnx"));
    QVERIFY2(contains(garbage, path("garbage.onnx") + ": OpenCV " CV_VERSION "'s ONNX importer cannot load it"), garbage.c_str());

    std::ofstream(path("two.txt")) << "red block\ngreen block\n";
    const std::string two = openError(path("seg.onnx"), path("two.txt"));
    QVERIFY2(contains(two, path("two.txt") + ": names 2 classes, the network " + path("seg.onnx") + " scores 3"), two.c_str());

    const std::string noClasses = openError(path("seg.onnx"), dir() + "/nowhere.txt");
    QVERIFY2(contains(noClasses, dir() + "/nowhere.txt: no such file"), noClasses.c_str());
  }

  void the_segmenter_choice_goes_through_makeSegmenter() {
    auto made = gw::document::makeSegmenter("onnx:" + path("seg.onnx") + ":" + path("classes.txt"), "", {});
    QVERIFY2(made, made ? "" : made.error().c_str());
    QCOMPARE((*made)->name(), std::string("onnx"));
    auto seg = (*made)->segment(frameWith({kBlue}));
    QVERIFY2(seg, seg ? "" : seg.error().c_str());
    QCOMPARE(seg->objects.at(0).name, std::string("blue block"));

    auto byMasks = gw::document::makeSegmenter("", "", {});  // no choice: as before
    QVERIFY(byMasks);
    QCOMPARE((*byMasks)->name(), std::string("tabletop"));

    auto unknown = gw::document::makeSegmenter("yolo", "", {});
    QVERIFY(!unknown);
    QVERIFY2(contains(unknown.error(), "expected onnx:MODEL.onnx[:CLASSES.txt], got 'yolo'"), unknown.error().c_str());
    auto empty = gw::document::makeSegmenter("onnx:", "", {});
    QVERIFY(!empty);
    QVERIFY2(contains(empty.error(), "expected onnx:MODEL.onnx or onnx:MODEL.onnx:CLASSES.txt"), empty.error().c_str());
    auto missing = gw::document::makeSegmenter("onnx:" + dir() + "/none.onnx", "", {});
    QVERIFY(!missing);
    QVERIFY2(contains(missing.error(), dir() + "/none.onnx: no such file"), missing.error().c_str());
  }
};

GW_TEST_APPLESS_MAIN(OnnxSegmenterTest)

}  // namespace onnx_segmenter_test

#include "onnx_segmenter_test.moc"
