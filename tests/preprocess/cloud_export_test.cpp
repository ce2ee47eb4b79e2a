// The exported cloud's steps: voxel sampling gives exactly PCL VoxelGrid's points (same voxels,
// same means to 0.1 mm) on real and transformed frames; the flying-pixel filter drops points that
// float between a foreground and a background surface and keeps the surfaces and their edges;
// the piece test drops the clumps of flying pixels the ring test keeps, and keeps small objects.
#include "preprocess/preprocess.h"
#include "sensors/pcd_input.h"
#include "support/synthetic_frames.h"
#include "support/test_main.h"

#include <QtTest>
#include <pcl/filters/voxel_grid.h>

#include <cmath>
#include <map>
#include <tuple>

namespace cloud_export_test {

using namespace gw;

namespace {

using Key = std::tuple<long, long, long>;

Key keyOf(const pcl::PointXYZ& p, double leaf) {
  return {static_cast<long>(std::floor(p.x / leaf)), static_cast<long>(std::floor(p.y / leaf)),
          static_cast<long>(std::floor(p.z / leaf))};
}

// PCL's VoxelGrid on the frame's points, in the base frame.
pcl::PointCloud<pcl::PointXYZ> pclVoxels(const Frame& frame, double leaf) {
  auto points = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (int v = 0; v < frame.height(); ++v)
    for (int u = 0; u < frame.width(); ++u)
      if (frame.hasPoint(u, v)) {
        const Eigen::Vector3d p = frame.pointBase(u, v);
        points->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
      }
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(points);
  grid.setLeafSize(static_cast<float>(leaf), static_cast<float>(leaf), static_cast<float>(leaf));
  pcl::PointCloud<pcl::PointXYZ> out;
  grid.filter(out);
  return out;
}

}  // namespace

class CloudExportTest : public QObject {
  Q_OBJECT

 private slots:
  void voxel_sampling_gives_pcl_voxelgrids_points_data() {
    QTest::addColumn<double>("leaf");
    QTest::addColumn<bool>("moved");
    QTest::newRow("1 cm, camera at the base") << 0.01 << false;
    QTest::newRow("1 cm, camera moved and turned") << 0.01 << true;
    QTest::newRow("3 cm") << 0.03 << false;
  }
  void voxel_sampling_gives_pcl_voxelgrids_points() {
    QFETCH(double, leaf);
    QFETCH(bool, moved);
    auto frame = sensors::loadOrganizedPcd(test::sharedData("pcd/table_scene_mug_stereo_textured.pcd"));
    QVERIFY2(frame.ok(), frame.error().c_str());
    if (moved)
      frame->cameraToBase = Eigen::Translation3d(0.3, -0.2, 0.9) * Eigen::AngleAxisd(2.0, Eigen::Vector3d(1, 1, 0).normalized());
    const auto ours = preprocess::voxelSample(*frame, leaf, true);
    const auto theirs = pclVoxels(*frame, leaf);
    QCOMPARE(ours->size(), theirs.size());
    std::map<Key, pcl::PointXYZ> byVoxel;
    for (const auto& p : theirs) byVoxel[keyOf(p, leaf)] = p;
    int mismatched = 0;
    for (const auto& p : *ours) {
      // A mean lies in its voxel: PCL's mean of the same voxel is in this key's cell or, for a
      // mean on a boundary, a neighbouring one.
      const auto [x, y, z] = keyOf(p, leaf);
      float best = 1e9f;
      for (long dx = -1; dx <= 1; ++dx)
        for (long dy = -1; dy <= 1; ++dy)
          for (long dz = -1; dz <= 1; ++dz) {
            const auto it = byVoxel.find({x + dx, y + dy, z + dz});
            if (it != byVoxel.end()) best = std::min(best, (p.getVector3fMap() - it->second.getVector3fMap()).norm());
          }
      if (best > 1e-4f) ++mismatched;  // PCL sums in single precision: 0.1 mm over ~100 points
    }
    // A point on a voxel boundary can fall on the other side in PCL's single-precision index
    // arithmetic: at most one voxel in a thousand differs.
    QVERIFY2(mismatched <= static_cast<int>(ours->size() / 1000), qPrintable(QString("%1 of %2 voxels differ").arg(mismatched).arg(ours->size())));
  }

  void voxel_sampling_keeps_only_the_kept_pixels() {
    const Frame f = test::syntheticFrame(100, 100, [](int, int) { return 1.0; });
    cv::Mat keep(100, 100, CV_8U, cv::Scalar(0));
    keep(cv::Rect(0, 0, 50, 100)).setTo(255);
    const auto all = preprocess::voxelSample(f, 0.01, true), half = preprocess::voxelSample(f, 0.01, true, keep);
    QVERIFY(half->size() > all->size() * 4 / 10 && half->size() < all->size() * 6 / 10);
    for (const auto& p : *half) QVERIFY(p.x < 0.001f);  // the left half: x < 0
  }

  void flying_pixels_between_two_surfaces_are_dropped_data() {
    QTest::addColumn<int>("bandWidth");
    QTest::newRow("one pixel wide") << 1;
    QTest::newRow("two pixels wide") << 2;
  }
  void flying_pixels_between_two_surfaces_are_dropped() {
    // A wall at 1.2 m, a box at 0.7 m over columns 40..79, and between them a band of pixels
    // whose depth is mixed from both (a stereo or time-of-flight sensor at the box's edge).
    QFETCH(int, bandWidth);
    const Frame f = test::syntheticFrame(120, 80, [&](int u, int v) {
      if (u >= 40 && u < 80) return 0.7;
      if (u >= 80 && u < 80 + bandWidth) return 0.7 + 0.5 * (0.3 + 0.4 * ((u + v) % 2));
      return 1.2;
    });
    const cv::Mat keep = preprocess::flyingPixelInliers(f);
    int bandKept = 0, surfaceDropped = 0, surface = 0;
    for (int v = 2; v < 78; ++v)
      for (int u = 2; u < 118; ++u) {
        const bool band = u >= 80 && u < 80 + bandWidth;
        if (band) bandKept += keep.at<uchar>(v, u) ? 1 : 0;
        else ++surface, surfaceDropped += keep.at<uchar>(v, u) ? 0 : 1;
      }
    QCOMPARE(bandKept, 0);
    QVERIFY2(surfaceDropped == 0, qPrintable(QString("%1 of %2 surface points dropped").arg(surfaceDropped).arg(surface)));
  }

  void a_tilted_surface_and_its_border_are_kept() {
    // A floor seen at a grazing angle (depth grows fast down the image) and the image border.
    const Frame f = test::syntheticFrame(100, 100, [](int, int v) { return 0.8 + 0.004 * v; });
    const cv::Mat keep = preprocess::flyingPixelInliers(f);
    QCOMPARE(cv::countNonZero(keep), 100 * 100);
  }

  void the_exported_cloud_has_no_point_between_box_and_wall() {
    const Frame f = test::syntheticFrame(120, 80, [](int u, int v) {
      if (u >= 40 && u < 80) return 0.7;
      if (u == 80) return 0.75 + 0.1 * (v % 4);
      return 1.2;
    });
    const auto cloud = preprocess::exportCloud(f, 0.01);
    QVERIFY(cloud->size() > 100);
    for (const auto& p : *cloud) QVERIFY2(std::abs(p.z - 0.7f) < 0.01f || std::abs(p.z - 1.2f) < 0.01f, qPrintable(QString::number(p.z)));
  }

  void isolated_blobs_beside_an_object_are_dropped_and_the_object_stays() {
    // A wall at 1.2 m, a box at 0.7 m (columns 40..79, rows 20..59) and, beside it, three blobs
    // floating at 0.9 m whose pixels agree with one another (flying pixels a stereo matcher left
    // in clumps): the ring test keeps their inner pixels. A lone 12-pixel square at 0.7 m (1.7 cm,
    // 2.8 cm² of surface) is a small real object and stays.
    const auto blob = [](int u, int v) {
      return (u >= 84 && u < 89 && v >= 25 && v < 30) || (u >= 86 && u < 90 && v >= 40 && v < 44) ||
             (u >= 84 && u < 90 && v >= 50 && v < 53);
    };
    const auto box = [](int u, int v) { return u >= 40 && u < 80 && v >= 20 && v < 60; };
    const auto small = [](int u, int v) { return u >= 120 && u < 132 && v >= 30 && v < 42; };
    const Frame f = test::syntheticFrame(160, 100, [&](int u, int v) {
      if (box(u, v) || small(u, v)) return 0.7;
      if (blob(u, v)) return 0.9 + 0.002 * ((u + v) % 2);
      return 1.2;
    });
    const cv::Mat ring = preprocess::flyingPixelInliers(f);
    cv::Mat kept = ring.clone();
    const int dropped = preprocess::dropIsolatedPieces(f, kept);
    QVERIFY(dropped > 0);
    int blobRing = 0, blobKept = 0, boxRing = 0, boxKept = 0, smallKept = 0, wallLost = 0;
    for (int v = 0; v < f.height(); ++v)
      for (int u = 0; u < f.width(); ++u) {
        const bool r = ring.at<uchar>(v, u) != 0, k = kept.at<uchar>(v, u) != 0;
        if (blob(u, v)) blobRing += r, blobKept += k;
        else if (box(u, v)) boxRing += r, boxKept += k;
        else if (small(u, v)) smallKept += k;
        else wallLost += r && !k;
      }
    QVERIFY2(blobRing > 0, "the ring test alone keeps part of the blobs");
    QCOMPARE(blobKept, 0);
    QCOMPARE(boxKept, boxRing);
    QCOMPARE(boxKept, 40 * 40);
    QCOMPARE(smallKept, 12 * 12);
    QCOMPARE(wallLost, 0);
    QCOMPARE(cv::countNonZero(preprocess::exportInliers(f)), cv::countNonZero(kept));
    const auto cloud = preprocess::exportCloud(f, 0.01);
    int nearBox = 0;
    for (const auto& p : *cloud) {
      QVERIFY2(std::abs(p.z - 0.7f) < 0.01f || std::abs(p.z - 1.2f) < 0.01f, qPrintable(QString::number(p.z)));
      nearBox += std::abs(p.z - 0.7f) < 0.01f ? 1 : 0;
    }
    QVERIFY(nearBox >= 25);  // the box's 5.6 cm square and the small one, in 1 cm voxels
  }

  void a_lone_point_and_an_empty_mask_are_handled() {
    const Frame f = test::syntheticFrame(20, 20, [](int u, int v) { return u == 10 && v == 10 ? 1.0 : 0.0; });
    cv::Mat keep(20, 20, CV_8U, cv::Scalar(0));
    keep.at<uchar>(10, 10) = 255;
    QCOMPARE(preprocess::dropIsolatedPieces(f, keep), 1);
    QCOMPARE(cv::countNonZero(keep), 0);
    QCOMPARE(preprocess::dropIsolatedPieces(f, keep), 0);
    cv::Mat wrongSize(10, 10, CV_8U, cv::Scalar(255));
    QCOMPARE(preprocess::dropIsolatedPieces(f, wrongSize), 0);
  }
};

GW_TEST_APPLESS_MAIN(CloudExportTest)

}  // namespace cloud_export_test

#include "cloud_export_test.moc"
