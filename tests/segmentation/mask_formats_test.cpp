// Masks as SAM / Grounded-SAM / Detectron2 users have them: COCO JSON (compressed and uncompressed
// RLE, polygons, category names) and folders of one PNG per object, written by a separate Python
// writer (data/write_coco_masks.py, from the COCO format's description) and read through the
// mask-file segmenter, names and all; bad files are errors naming the file and the annotation.
#include "segmentation/mask_formats.h"
#include "segmentation/segmentation.h"
#include "support/scratch.h"
#include "support/synthetic_frames.h"
#include "support/test_main.h"

#include <QProcess>
#include <QtTest>

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>

namespace mask_formats_test {

namespace {

constexpr int kWidth = 160, kHeight = 120;

std::string dir() { return gw::test::scratchRoot() + "/mask_formats"; }

gw::Frame frame() {
  gw::Frame f = gw::test::syntheticFrame(kWidth, kHeight, [](int, int) { return 1.0; });
  f.source = "/somewhere/frame.png + /somewhere/depth.png";
  return f;
}

cv::Mat truth(const char* name) { return cv::imread(dir() + "/" + name + ".pgm", cv::IMREAD_GRAYSCALE) > 0; }

// Pixels of label k in the segmentation, as a 0/255 mask.
cv::Mat maskOf(const gw::segmentation::Segmentation& s, int k) { return s.labels == k; }

double iou(const cv::Mat& a, const cv::Mat& b) {
  return double(cv::countNonZero(a & b)) / std::max(1, cv::countNonZero(a | b));
}

std::string writeText(const std::string& name, const std::string& text) {
  const std::string path = dir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

}  // namespace

class MaskFormatsTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    std::filesystem::remove_all(dir());
    std::filesystem::create_directories(dir());
    const int code = QProcess::execute("python3", {QString(GW_SOURCE_DIR) + "/tests/segmentation/data/write_coco_masks.py",
                                                   QString::fromStdString(dir()), QString::number(kWidth),
                                                   QString::number(kHeight)});
    QCOMPARE(code, 0);
  }

  void a_coco_file_gives_every_object_with_its_category_name() {
    gw::segmentation::MaskFileSegmenter segmenter(dir() + "/coco.json", {});
    auto s = segmenter.segment(frame());
    QVERIFY2(s, s ? "" : s.error().c_str());
    QCOMPARE(s->objects.size(), size_t(3));
    QCOMPARE(s->objects[0].name, std::string("mug"));
    QCOMPARE(s->objects[1].name, std::string("plate"));
    QCOMPARE(s->objects[2].name, std::string("spoon"));
    // RLE masks, compressed (mug) and uncompressed (plate), are exact
    QCOMPARE(cv::countNonZero(maskOf(*s, 1) != truth("mug")), 0);
    QCOMPARE(cv::countNonZero(maskOf(*s, 2) != truth("plate")), 0);
    QVERIFY(cv::countNonZero(truth("mug")) > 1000);
    // a polygon is filled: edge pixels may differ between rasterisers
    const double spoon = iou(maskOf(*s, 3), truth("spoon"));
    QVERIFY2(spoon > 0.9, qPrintable(QString("IoU %1").arg(spoon)));
  }

  void a_sam_mask_list_without_names_numbers_its_objects() {
    auto masks = gw::segmentation::readCocoMasks(dir() + "/sam.json", kWidth, kHeight, "frame.png");
    QVERIFY2(masks, masks ? "" : masks.error().c_str());
    QCOMPARE(masks->size(), size_t(2));
    QCOMPARE((*masks)[0].name, std::string("object_1"));
    QCOMPARE((*masks)[1].name, std::string("object_2"));
    QCOMPARE(cv::countNonZero((*masks)[1].mask != truth("plate")), 0);
  }

  void a_folder_of_pngs_names_objects_by_file_name() {
    gw::segmentation::MaskFileSegmenter segmenter(dir() + "/folder", {});
    auto s = segmenter.segment(frame());
    QVERIFY2(s, s ? "" : s.error().c_str());
    QCOMPARE(s->objects.size(), size_t(3));
    QCOMPARE(s->objects[0].name, std::string("mug"));
    QCOMPARE(s->objects[1].name, std::string("plate"));
    QCOMPARE(s->objects[2].name, std::string("spoon"));
    for (int k = 1; k <= 3; ++k) QVERIFY(cv::countNonZero(maskOf(*s, k)) > 0);
    QCOMPARE(cv::countNonZero(maskOf(*s, 1) != truth("mug")), 0);
  }

  void a_scene_files_entry_makes_an_object_fragile() {
    gw::segmentation::ObjectNaming naming;
    naming.known.push_back({2, "dinner plate", true});
    gw::segmentation::MaskFileSegmenter segmenter(dir() + "/coco.json", naming);
    auto s = segmenter.segment(frame());
    QVERIFY(s);
    QCOMPARE(s->objects[1].name, std::string("dinner plate"));
    QVERIFY(s->objects[1].fragile);
    QVERIFY(!s->objects[0].fragile);
  }

  void the_smaller_mask_wins_where_masks_overlap() {
    const std::string folder = dir() + "/overlap";
    std::filesystem::create_directories(folder);
    cv::Mat table(kHeight, kWidth, CV_8U, cv::Scalar(255)), cup(kHeight, kWidth, CV_8U, cv::Scalar(0));
    cup(cv::Rect(10, 10, 20, 20)).setTo(cv::Scalar(255));
    QVERIFY(cv::imwrite(folder + "/cup.png", cup));
    QVERIFY(cv::imwrite(folder + "/table.png", table));
    gw::segmentation::MaskFileSegmenter segmenter(folder, {});
    auto s = segmenter.segment(frame());
    QVERIFY(s);
    QCOMPARE(s->objects[0].name, std::string("cup"));
    QCOMPARE(cv::countNonZero(maskOf(*s, 1)), 400);
    QCOMPARE(cv::countNonZero(maskOf(*s, 2)), kWidth * kHeight - 400);
  }

  void compressed_counts_decode_as_documented_data() {
    QTest::addColumn<QString>("counts");
    QTest::addColumn<QList<int>>("runs");
    // one character a count: '0' + value (below 16, no sign bit, no "more" bit)
    QTest::newRow("small counts") << "121" << QList<int>{1, 2, 1};
    // 'P' = '0' + 0x20: value 0 and more follows; then '1' => 1 << 5 = 32
    QTest::newRow("a count of two groups") << "P1" << QList<int>{32};
    // the fourth count is stored as its difference to the second: 5, 3, 4, then 2 + 3 = 5
    QTest::newRow("differences from the fourth count") << "5342" << QList<int>{5, 3, 4, 5};
    // a negative difference: 'O' = '0' + 31, sign bit 0x10 set => 31 - 32 = -1; 12 - 1 = 11
    QTest::newRow("a negative difference") << "2<2O" << QList<int>{2, 12, 2, 11};
  }
  void compressed_counts_decode_as_documented() {
    QFETCH(QString, counts);
    QFETCH(QList<int>, runs);
    auto decoded = gw::segmentation::decodeCocoCountsString(counts.toStdString());
    QVERIFY2(decoded, decoded ? "" : decoded.error().c_str());
    QList<int> got;
    for (auto c : *decoded) got << int(c);
    QCOMPARE(got, runs);
  }

  void bad_mask_files_name_the_file_and_the_problem_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<QString>("expected");
    const QString size = QString("[%1, %2]").arg(kHeight).arg(kWidth);
    QTest::newRow("not JSON") << "{\"annotations\": [" << "";
    QTest::newRow("no annotations") << "{\"images\": []}" << "needs 'annotations'";
    QTest::newRow("runs that do not fill the mask")
        << "[{\"segmentation\": {\"size\": " + size + ", \"counts\": [5, 10]}}]" << "annotations[0]: run lengths add up to 15";
    QTest::newRow("a mask of another size") << "[{\"segmentation\": {\"size\": [10, 10], \"counts\": [100]}}]"
                                            << "annotations[0]: mask is 10x10 but the frame is 160x120";
    QTest::newRow("a character outside the alphabet")
        << "[{\"segmentation\": {\"size\": " + size + ", \"counts\": \"12~\"}}]" << "outside '0'..'o'";
    QTest::newRow("a compressed string cut inside a number")
        << "[{\"segmentation\": {\"size\": " + size + ", \"counts\": \"1P\"}}]" << "ends inside a number";
    QTest::newRow("a polygon of two points") << "[{\"segmentation\": [[1, 2, 3, 4]]}]" << "at least 3 points";
    QTest::newRow("no segmentation") << "[{\"category_id\": 1}]" << "annotations[0]: missing key 'segmentation'";
    QTest::newRow("an image not in the file")
        << "{\"images\": [{\"id\": 1, \"file_name\": \"a.png\"}, {\"id\": 2, \"file_name\": \"b.png\"}], \"annotations\": []}"
        << "none has file_name 'frame.png'";
  }
  void bad_mask_files_name_the_file_and_the_problem() {
    QFETCH(QString, text);
    QFETCH(QString, expected);
    const std::string path = writeText("bad.json", text.toStdString());
    gw::segmentation::MaskFileSegmenter segmenter(path, {});
    auto s = segmenter.segment(frame());
    QVERIFY(!s);
    QVERIFY2(QString::fromStdString(s.error()).startsWith(QString::fromStdString(path)), s.error().c_str());
    QVERIFY2(QString::fromStdString(s.error()).contains(expected), s.error().c_str());
  }

  void an_empty_folder_says_what_it_expected() {
    const std::string folder = dir() + "/empty";
    std::filesystem::create_directories(folder);
    gw::segmentation::MaskFileSegmenter segmenter(folder, {});
    auto s = segmenter.segment(frame());
    QVERIFY(!s);
    QVERIFY2(QString::fromStdString(s.error()).contains("no .png mask in the folder"), s.error().c_str());
  }
};

GW_TEST_APPLESS_MAIN(MaskFormatsTest)

}  // namespace mask_formats_test

#include "mask_formats_test.moc"
