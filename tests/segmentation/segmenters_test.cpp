// The tabletop segmenter on the two real PCD scenes (object counts and centroids as measured,
// with tolerance) and the mask-file segmenter's renumbering and error cases.
#include "segmentation/segmentation.h"
#include "sensors/pcd_input.h"
#include "support/synthetic_frames.h"

#include <QtTest>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>

using namespace gw;

namespace {
std::string tmp(const std::string& name) {
  std::filesystem::create_directories(GW_TEST_TMP);
  return std::string(GW_TEST_TMP) + "/" + name;
}
}  // namespace

class SegmentersTest : public QObject {
  Q_OBJECT

 private slots:
  void tabletop_finds_carton_and_bottles_as_separate_objects() {
    auto frame = sensors::loadOrganizedPcd(test::sharedData("pcd/milk_cartoon_all_small_clorox.pcd"));
    QVERIFY2(frame.ok(), frame.error().c_str());
    segmentation::TabletopSegmenter segmenter;
    auto seg = segmenter.segment(*frame);
    QVERIFY2(seg.ok(), seg.error().c_str());
    // Measured: the detergent bottle (139.7, 224.1), the milk carton (281.4, 143.7) and the
    // Clorox bottle (447.0, 177.2), numbered left to right.
    QCOMPARE(static_cast<int>(seg->objects.size()), 3);
    const auto centroids = segmentation::maskCentroids(*seg);
    const auto counts = segmentation::maskPixelCounts(*seg);
    const cv::Point2d expected[] = {{139.7, 224.1}, {281.4, 143.7}, {447.0, 177.2}};
    for (int k = 0; k < 3; ++k) {
      QVERIFY2(cv::norm(centroids[static_cast<size_t>(k)] - expected[k]) < 8.0, qPrintable(QString("object %1").arg(k + 1)));
      QVERIFY(counts[static_cast<size_t>(k)] > 8000 && counts[static_cast<size_t>(k)] < 16000);
    }
    QVERIFY(seg->tablePlaneCamera.has_value());
  }

  void tabletop_finds_the_mug() {
    auto frame = sensors::loadOrganizedPcd(test::sharedData("pcd/table_scene_mug_stereo_textured.pcd"));
    QVERIFY2(frame.ok(), frame.error().c_str());
    segmentation::TabletopSegmenter segmenter(segmentation::TabletopParams{}, segmentation::ObjectNaming{{{1, "mug", true}}});
    auto seg = segmenter.segment(*frame);
    QVERIFY2(seg.ok(), seg.error().c_str());
    QCOMPARE(static_cast<int>(seg->objects.size()), 1);
    QCOMPARE(seg->objects[0].name, std::string("mug"));
    QVERIFY(seg->objects[0].fragile);
    const cv::Point2d c = segmentation::maskCentroids(*seg)[0];
    // Measured: centroid (401.3, 306.1) with 15,078 pixels.
    QVERIFY2(std::abs(c.x - 401.3) < 8 && std::abs(c.y - 306.1) < 8, qPrintable(QString("%1 %2").arg(c.x).arg(c.y)));
    QVERIFY(segmentation::maskPixelCounts(*seg)[0] > 10000);
  }

  void tabletop_refuses_a_frame_without_a_table() {
    const Frame f = test::syntheticFrame(40, 30, [](int, int) { return std::nan(""); });
    segmentation::TabletopSegmenter segmenter;
    auto seg = segmenter.segment(f);
    QVERIFY(!seg.ok());
    QVERIFY(seg.error().find("too few 3D points") != std::string::npos);
  }

  void mask_file_renumbers_labels_and_keeps_names() {
    const Frame f = test::syntheticFrame(40, 30, [](int, int) { return 1.0; });
    cv::Mat labels(30, 40, CV_8U, cv::Scalar(0));
    labels(cv::Rect(2, 2, 10, 10)).setTo(7);
    labels(cv::Rect(20, 5, 10, 10)).setTo(3);
    const std::string path = tmp("labels.png");
    QVERIFY(cv::imwrite(path, labels));
    segmentation::MaskFileSegmenter segmenter(path, segmentation::ObjectNaming{{{7, "cup", true}}});
    auto seg = segmenter.segment(f);
    QVERIFY2(seg.ok(), seg.error().c_str());
    QCOMPARE(static_cast<int>(seg->objects.size()), 2);
    QCOMPARE(seg->objects[0].name, std::string("object_3"));  // file label 3 -> 1
    QCOMPARE(seg->objects[1].name, std::string("cup"));       // file label 7 -> 2
    QVERIFY(seg->objects[1].fragile);
    QCOMPARE(seg->labels.at<int>(3, 3), 2);
    QCOMPARE(segmentation::maskPixelCounts(*seg)[1], 100);
  }

  void mask_file_errors_name_the_file_and_problem_data() {
    QTest::addColumn<QString>("kind");
    QTest::addColumn<QString>("message");
    QTest::newRow("missing") << "missing" << "no such file";
    QTest::newRow("wrong size") << "size" << "but the frame is 40x30";
    QTest::newRow("all background") << "empty" << "has no object";
    QTest::newRow("not an image") << "garbage" << "not a readable image";
    QTest::newRow("colour image") << "colour" << "one channel";
  }
  void mask_file_errors_name_the_file_and_problem() {
    QFETCH(QString, kind);
    QFETCH(QString, message);
    const Frame f = test::syntheticFrame(40, 30, [](int, int) { return 1.0; });
    const std::string path = tmp("bad_" + kind.toStdString() + ".png");
    std::filesystem::remove(path);
    if (kind == "size") cv::imwrite(path, cv::Mat(10, 10, CV_8U, cv::Scalar(1)));
    if (kind == "empty") cv::imwrite(path, cv::Mat(30, 40, CV_8U, cv::Scalar(0)));
    if (kind == "garbage") {
      std::ofstream(path) << "this is not a png";
    }
    if (kind == "colour") cv::imwrite(path, cv::Mat(30, 40, CV_8UC3, cv::Scalar(1, 2, 3)));
    segmentation::MaskFileSegmenter segmenter(path, {});
    auto seg = segmenter.segment(f);
    QVERIFY(!seg.ok());
    QVERIFY2(seg.error().find(path) != std::string::npos, seg.error().c_str());
    QVERIFY2(seg.error().find(message.toStdString()) != std::string::npos, seg.error().c_str());
  }
};

QTEST_APPLESS_MAIN(SegmentersTest)
#include "segmenters_test.moc"
