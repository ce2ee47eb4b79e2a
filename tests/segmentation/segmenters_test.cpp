// The tabletop segmenter on the two real PCD scenes (the objects the scenes hold, each where PCL's
// own plane-and-clusters pipeline, run here on the same file, finds it) and the mask-file
// segmenter's renumbering and error cases.
#include "segmentation/segmentation.h"
#include "sensors/pcd_input.h"
#include "support/scratch.h"
#include "support/synthetic_frames.h"
#include "support/test_main.h"

#include <QtTest>
#include <opencv2/imgcodecs.hpp>
#include <pcl/ModelCoefficients.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <filesystem>
#include <fstream>

namespace segmenters_test {

using namespace gw;

namespace {
std::string tmp(const std::string& name) {
  std::filesystem::create_directories(gw::test::scratchDir());
  return std::string(gw::test::scratchDir()) + "/" + name;
}

struct PclCluster {
  cv::Point2d centroid;  // mean pixel of its points (the organized cloud's index is the pixel)
  std::size_t points = 0;
};

// PCL's own tabletop pipeline on the file, as a second opinion: the dominant plane by RANSAC
// (1 cm), the points 1.5 to 40 cm above it on the camera's side, Euclidean clusters of those
// (2 cm, at least 500 points).
std::vector<PclCluster> pclClusters(const std::string& path) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  if (pcl::io::loadPCDFile(path, *cloud) != 0 || cloud->width < 2) return {};
  pcl::PointCloud<pcl::PointXYZ>::Ptr finite(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<int> pixelOf;
  for (std::size_t i = 0; i < cloud->size(); ++i)
    if (std::isfinite((*cloud)[i].z)) finite->push_back((*cloud)[i]), pixelOf.push_back(int(i));
  pcl::SACSegmentation<pcl::PointXYZ> sac;
  sac.setModelType(pcl::SACMODEL_PLANE);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setDistanceThreshold(0.01);
  sac.setMaxIterations(500);
  pcl::ModelCoefficients plane;
  pcl::PointIndices onPlane;
  sac.setInputCloud(finite);
  sac.segment(onPlane, plane);
  if (plane.values.size() != 4) return {};
  Eigen::Vector4f n(plane.values[0], plane.values[1], plane.values[2], plane.values[3]);
  if (n[3] < 0) n = -n;  // the camera (the origin) on the positive side
  pcl::PointCloud<pcl::PointXYZ>::Ptr above(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<int> abovePixel;
  for (std::size_t i = 0; i < finite->size(); ++i) {
    const auto& p = (*finite)[i];
    const float h = n[0] * p.x + n[1] * p.y + n[2] * p.z + n[3];
    if (h > 0.015f && h < 0.4f) above->push_back(p), abovePixel.push_back(pixelOf[i]);
  }
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(above);
  std::vector<pcl::PointIndices> clusters;
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(0.02);
  ec.setMinClusterSize(500);
  ec.setMaxClusterSize(int(above->size()));
  ec.setSearchMethod(tree);
  ec.setInputCloud(above);
  ec.extract(clusters);
  std::vector<PclCluster> out;
  for (const auto& c : clusters) {
    PclCluster k;
    for (int i : c.indices) {
      const int pixel = abovePixel[std::size_t(i)];
      k.centroid += cv::Point2d(pixel % int(cloud->width), pixel / int(cloud->width));
    }
    k.points = c.indices.size();
    k.centroid /= double(k.points);
    out.push_back(k);
  }
  return out;
}

// Each of the segmenter's objects has a PCL cluster within 5 px of its mask centroid and with
// between 0.8 and 1.25 times its pixels.
QString disagreement(const segmentation::Segmentation& seg, const std::vector<PclCluster>& clusters) {
  const auto centroids = segmentation::maskCentroids(seg);
  const auto counts = segmentation::maskPixelCounts(seg);
  for (std::size_t k = 0; k < seg.objects.size(); ++k) {
    bool found = false;
    for (const auto& c : clusters)
      if (cv::norm(c.centroid - centroids[k]) < 5.0 && double(c.points) > 0.8 * double(counts[k]) &&
          double(c.points) < 1.25 * double(counts[k])) {
        qInfo("object %zu: mask centroid (%.1f, %.1f), %d px; PCL cluster (%.1f, %.1f), %zu points", k + 1,
              centroids[k].x, centroids[k].y, counts[k], c.centroid.x, c.centroid.y, c.points);
        found = true;
      }
    if (!found)
      return QStringLiteral("object %1 at (%2, %3) with %4 px has no PCL cluster near it (%5 clusters)")
          .arg(k + 1).arg(centroids[k].x).arg(centroids[k].y).arg(counts[k]).arg(clusters.size());
  }
  return {};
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
    // The scene holds a detergent bottle, the milk carton and a Clorox bottle, numbered left to right.
    QCOMPARE(static_cast<int>(seg->objects.size()), 3);
    const auto centroids = segmentation::maskCentroids(*seg);
    QVERIFY(centroids[0].x < centroids[1].x && centroids[1].x < centroids[2].x);
    const QString why = disagreement(*seg, pclClusters(test::sharedData("pcd/milk_cartoon_all_small_clorox.pcd")));
    QVERIFY2(why.isEmpty(), qPrintable(why));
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
    const QString why = disagreement(*seg, pclClusters(test::sharedData("pcd/table_scene_mug_stereo_textured.pcd")));
    QVERIFY2(why.isEmpty(), qPrintable(why));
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

GW_TEST_APPLESS_MAIN(SegmentersTest)

}  // namespace segmenters_test

#include "segmenters_test.moc"
