// Preprocessing steps on real and synthetic frames: ground removal (cone cells and RANSAC) takes
// the table and leaves the objects, depth filter and crop, voxel sampling, equalisation.
#include "preprocess/preprocess.h"
#include "segmentation/segmentation.h"
#include "sensors/pcd_input.h"
#include "support/synthetic_frames.h"
#include "support/test_main.h"

#include <QtTest>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/sample_consensus/sac_model_plane.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <random>

namespace preprocess_test {

using namespace gw;

namespace {
int countIn(const cv::Mat& removed, const cv::Mat& labels, bool object) {
  int n = 0;
  for (int v = 0; v < removed.rows; ++v)
    for (int u = 0; u < removed.cols; ++u)
      if (removed.at<uchar>(v, u) && ((labels.at<int>(v, u) > 0) == object)) ++n;
  return n;
}
}  // namespace

class PreprocessTest : public QObject {
  Q_OBJECT

 private slots:
  void ground_removal_takes_the_table_and_keeps_the_mug_data() {
    QTest::addColumn<bool>("coneCells");
    QTest::newRow("cone cells + PCA") << true;
    QTest::newRow("RANSAC") << false;
  }
  void ground_removal_takes_the_table_and_keeps_the_mug() {
    QFETCH(bool, coneCells);
    auto frame = sensors::loadOrganizedPcd(test::sharedData("pcd/table_scene_mug_stereo_textured.pcd"));
    QVERIFY2(frame.ok(), frame.error().c_str());
    segmentation::TabletopSegmenter segmenter;
    auto seg = segmenter.segment(*frame);
    QVERIFY(seg.ok());
    const int mugPixels = segmentation::maskPixelCounts(*seg)[0];
    Frame f = *frame;
    auto ground = coneCells ? preprocess::removeGroundConeCells(f) : preprocess::removeGroundRansac(f);
    QVERIFY2(ground.ok(), ground.error().c_str());
    const int objectRemoved = countIn(ground->removed, seg->labels, true);
    const int tableRemoved = countIn(ground->removed, seg->labels, false);
    QVERIFY2(tableRemoved > 100000, qPrintable(QString::number(tableRemoved)));
    QVERIFY2(objectRemoved < mugPixels / 10, qPrintable(QString("%1 of %2").arg(objectRemoved).arg(mugPixels)));
    if (coneCells) QVERIFY(ground->groundCells > 10);
  }

  void depth_filter_and_crop_clear_points_outside_data() {
    QTest::addColumn<bool>("crop");
    QTest::newRow("depth filter") << false;
    QTest::newRow("base-frame box") << true;
  }
  void depth_filter_and_crop_clear_points_outside() {
    QFETCH(bool, crop);
    Frame f = test::syntheticFrame(20, 10, [](int u, int) { return 0.5 + 0.1 * u; });
    const int removed = crop ? preprocess::cropToBox(f, Eigen::Vector3d(-10, -10, 0), Eigen::Vector3d(10, 10, 1.0))
                             : preprocess::filterDepth(f, 0.0, 1.0);
    QCOMPARE(removed, 14 * 10);  // depths 1.1 .. 2.4 m
    QVERIFY(f.hasPoint(5, 5));
    QVERIFY(!f.hasPoint(6, 5));
  }

  void voxel_sampling_keeps_one_point_per_voxel() {
    const Frame f = test::syntheticFrame(100, 100, [](int, int) { return 1.0; });
    const auto cloud = preprocess::voxelSample(f, 0.01, true);
    // The plane spans 0.2 m x 0.2 m at 1 m: about 20 x 20 voxels of 1 cm.
    QVERIFY2(cloud->size() >= 380 && cloud->size() <= 450, qPrintable(QString::number(cloud->size())));
  }

  void outlier_removal_drops_a_flying_point_and_keeps_the_surface() {
    auto cloud = preprocess::voxelSample(test::syntheticFrame(60, 60, [](int, int) { return 1.0; }), 0.005, false);
    const size_t surface = cloud->size();
    cloud->push_back(pcl::PointXYZ(0.0f, 0.0f, 0.9f));  // 10 cm in front of the plane
    const auto kept = preprocess::removeStatisticalOutliers(cloud);
    QVERIFY(kept->size() < surface + 1);
    QVERIFY(kept->size() > surface * 8 / 10);
    for (const auto& p : *kept) QVERIFY(std::abs(p.z - 1.0f) < 1e-3);
  }

  void plane_inliers_are_pcls_selection_data() {
    QTest::addColumn<QString>("scene");
    QTest::newRow("mug") << "pcd/table_scene_mug_stereo_textured.pcd";
    QTest::newRow("milk") << "pcd/milk_cartoon_all_small_clorox.pcd";
  }
  void plane_inliers_are_pcls_selection() {
    // The table plane and planes turned and moved about it, on every valid point of the real
    // scenes: exactly PCL's selectWithinDistance, point for point.
    QFETCH(QString, scene);
    auto frame = sensors::loadOrganizedPcd(test::sharedData(scene.toStdString()));
    QVERIFY2(frame.ok(), frame.error().c_str());
    auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    for (int v = 0; v < frame->height(); ++v)
      for (int u = 0; u < frame->width(); ++u)
        if (frame->hasPoint(u, v)) {
          const cv::Vec3f& p = frame->xyz.at<cv::Vec3f>(v, u);
          cloud->push_back(pcl::PointXYZ(p[0], p[1], p[2]));
        }
    pcl::Indices tableInliers;
    auto table = preprocess::fitSupportPlane(cloud, 0.015, tableInliers);
    QVERIFY(table.ok());
    pcl::SampleConsensusModelPlane<pcl::PointXYZ> model(cloud);
    std::mt19937 random(7);
    std::normal_distribution<float> turn(0.0f, 0.05f), shift(0.0f, 0.02f);
    size_t selected = 0;
    for (int k = 0; k < 20; ++k) {
      Eigen::Vector3f n = table->head<3>().cast<float>();
      float d = static_cast<float>((*table)[3]);
      if (k > 0) n = (n + Eigen::Vector3f(turn(random), turn(random), turn(random))).normalized(), d += shift(random);
      Eigen::VectorXf plane(4);
      plane << n, d;
      for (const double threshold : {0.015, 0.005}) {
        pcl::Indices ours, theirs;
        preprocess::planeInliers(*cloud, plane, threshold, ours);
        model.selectWithinDistance(plane, threshold, theirs);
        QCOMPARE(ours.size(), theirs.size());
        QVERIFY(ours == theirs);
        selected += ours.size();
      }
    }
    QVERIFY(selected > cloud->size());  // the planes do cut the scene
    QCOMPARE(tableInliers.size() > cloud->size() / 3, true);
  }

  void the_support_plane_is_pcls_sacsegmentation_data() {
    QTest::addColumn<QString>("scene");
    QTest::addColumn<int>("stride");
    QTest::newRow("mug, every point") << "pcd/table_scene_mug_stereo_textured.pcd" << 1;
    QTest::newRow("mug, every 3rd point") << "pcd/table_scene_mug_stereo_textured.pcd" << 3;
    QTest::newRow("milk, every point") << "pcd/milk_cartoon_all_small_clorox.pcd" << 1;
    QTest::newRow("milk, every 3rd point") << "pcd/milk_cartoon_all_small_clorox.pcd" << 3;
  }
  void the_support_plane_is_pcls_sacsegmentation() {
    // fitSupportPlane runs RANSAC with its own scoring loop: the same plane and inliers as
    // pcl::SACSegmentation (plane, RANSAC, 300 iterations, optimised), bit for bit.
    QFETCH(QString, scene);
    QFETCH(int, stride);
    auto frame = sensors::loadOrganizedPcd(test::sharedData(scene.toStdString()));
    QVERIFY2(frame.ok(), frame.error().c_str());
    auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    int k = 0;
    for (int v = 0; v < frame->height(); ++v)
      for (int u = 0; u < frame->width(); ++u)
        if (frame->hasPoint(u, v) && k++ % stride == 0) {
          const cv::Vec3f& p = frame->xyz.at<cv::Vec3f>(v, u);
          cloud->push_back(pcl::PointXYZ(p[0], p[1], p[2]));
        }
    pcl::Indices ours;
    auto plane = preprocess::fitSupportPlane(cloud, 0.015, ours);
    QVERIFY(plane.ok());
    pcl::SACSegmentation<pcl::PointXYZ> seg;
    seg.setOptimizeCoefficients(true);
    seg.setModelType(pcl::SACMODEL_PLANE);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setDistanceThreshold(0.015);
    seg.setMaxIterations(300);
    seg.setInputCloud(cloud);
    pcl::PointIndices theirs;
    pcl::ModelCoefficients c;
    seg.segment(theirs, c);
    QCOMPARE(c.values.size(), size_t{4});
    QVERIFY(ours == theirs.indices);
    Eigen::Vector4d expected(c.values[0], c.values[1], c.values[2], c.values[3]);
    expected /= expected.head<3>().norm();
    if (expected[3] < 0) expected = -expected;
    QCOMPARE((*plane - expected).cwiseAbs().maxCoeff(), 0.0);
  }

  void equalisation_stretches_a_dull_image() {
    cv::Mat dull(50, 50, CV_8UC3);
    for (int v = 0; v < 50; ++v) dull.row(v).setTo(cv::Scalar(100 + v / 5, 100 + v / 5, 100 + v / 5));
    const cv::Mat eq = preprocess::equalizeColour(dull);
    QCOMPARE(eq.size(), dull.size());
    double lo, hi;
    cv::minMaxLoc(eq.reshape(1), &lo, &hi);
    QVERIFY(hi - lo > 150);
  }
};

GW_TEST_APPLESS_MAIN(PreprocessTest)

}  // namespace preprocess_test

#include "preprocess_test.moc"
