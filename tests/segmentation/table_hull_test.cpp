// The table's hull from its candidate points only (the points not strictly inside the octagon of
// extreme points) is cv::convexHull of all the points, vertex for vertex, on the real scenes'
// table points and on point sets with duplicates, collinear edges and all points on a line.
#include "segmentation/tabletop_table.h"
#include "sensors/pcd_input.h"
#include "support/synthetic_frames.h"
#include "support/test_main.h"

#include <QtTest>
#include <opencv2/imgproc.hpp>

#include <random>

namespace table_hull_test {

using namespace gw;

namespace {

std::vector<cv::Point2f> hullOf(const std::vector<cv::Point2f>& points) {
  std::vector<cv::Point2f> hull;
  cv::convexHull(points, hull);
  return hull;
}

bool sameHull(const std::vector<cv::Point2f>& points, QString& why) {
  const std::vector<cv::Point2f> candidates = segmentation::tabletop_detail::hullCandidates(points);
  const auto all = hullOf(points), fromCandidates = hullOf(candidates);
  if (all != fromCandidates) {
    why = QString("%1 points, %2 candidates: hulls of %3 and %4 vertices differ")
              .arg(points.size()).arg(candidates.size()).arg(all.size()).arg(fromCandidates.size());
    return false;
  }
  return true;
}

}  // namespace

class TableHullTest : public QObject {
  Q_OBJECT

 private slots:
  void the_hull_of_the_candidates_is_the_hull_on_the_real_scenes_data() {
    QTest::addColumn<QString>("scene");
    QTest::newRow("mug") << "pcd/table_scene_mug_stereo_textured.pcd";
    QTest::newRow("milk") << "pcd/milk_cartoon_all_small_clorox.pcd";
  }
  void the_hull_of_the_candidates_is_the_hull_on_the_real_scenes() {
    QFETCH(QString, scene);
    auto frame = sensors::loadOrganizedPcd(test::sharedData(scene.toStdString()));
    QVERIFY2(frame.ok(), frame.error().c_str());
    auto table = segmentation::tabletop_detail::findTable(*frame, segmentation::TabletopParams{});
    QVERIFY2(table.ok(), table.ok() ? "" : table.error().c_str());
    // Every sampled point in the table's plane coordinates (the table's own inliers and the rest).
    std::vector<cv::Point2f> flat;
    for (const auto& p : *table->points.cloud) flat.push_back(table->table.inPlane(Eigen::Vector3d(p.x, p.y, p.z)));
    QString why;
    QVERIFY2(sameHull(flat, why), qPrintable(why));
    const auto candidates = segmentation::tabletop_detail::hullCandidates(flat);
    QVERIFY2(candidates.size() < flat.size() / 4, qPrintable(QString("%1 of %2").arg(candidates.size()).arg(flat.size())));
    QVERIFY(table->table.hull.size() >= 3);
  }

  void the_hull_of_the_candidates_is_the_hull_on_awkward_sets() {
    std::mt19937 random(3);
    std::uniform_real_distribution<float> coordinate(-1.0f, 1.0f);
    std::uniform_int_distribution<int> cell(-20, 20);
    QString why;
    for (int trial = 0; trial < 200; ++trial) {
      std::vector<cv::Point2f> points;
      const int n = 64 + trial * 10;
      for (int i = 0; i < n; ++i) {
        switch (trial % 4) {
          case 0: points.emplace_back(coordinate(random), coordinate(random)); break;
          // On a coarse grid: many duplicates and many points on the hull's edges.
          case 1: points.emplace_back(0.05f * cell(random), 0.05f * cell(random)); break;
          // A disc (no straight edge), then a square with points along its sides.
          case 2: {
            const float a = coordinate(random) * 3.2f, r = std::abs(coordinate(random));
            points.emplace_back(r * std::cos(a), r * std::sin(a));
            break;
          }
          default: {
            const float s = coordinate(random);
            const int side = i % 5;
            points.emplace_back(side == 0 ? -1.0f : side == 1 ? 1.0f : s, side == 2 ? -1.0f : side == 3 ? 1.0f : coordinate(random));
          }
        }
      }
      QVERIFY2(sameHull(points, why), qPrintable(QString("trial %1: ").arg(trial) + why));
    }
    std::vector<cv::Point2f> line;
    for (int i = 0; i < 100; ++i) line.emplace_back(0.01f * i, 0.5f - 0.02f * i);
    QVERIFY2(sameHull(line, why), qPrintable(why));
    const std::vector<cv::Point2f> same(100, cv::Point2f(0.3f, 0.2f));
    QVERIFY2(sameHull(same, why), qPrintable(why));
  }
};

GW_TEST_APPLESS_MAIN(TableHullTest)

}  // namespace table_hull_test

#include "table_hull_test.moc"
