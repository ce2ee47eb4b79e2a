// Path clearance through the kd-tree against brute force, reading real binary PCD files, and
// the scene reader's handling of bad files.
#include "core/files.h"
#include "plan/obstacles.h"
#include "plan/scene.h"
#include "support/scratch.h"
#include "support/test_main.h"

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <QtTest>

#include <random>

namespace obstacles_test {

using namespace gw;
using namespace gw::plan;

namespace {

const std::string kTmp = gw::test::scratchDir();

}  // namespace

class ObstaclesTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() { QVERIFY(ensureDirectory(kTmp).ok()); }

  void clearance_counts_exactly_the_points_brute_force_finds() {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    std::vector<Eigen::Vector3f> points(20000);
    for (auto& p : points) p = {u(rng), u(rng), u(rng) * 0.5f};
    const auto cloud = ObstacleCloud::fromPoints(points);
    QCOMPARE(cloud->size(), points.size());
    for (int trial = 0; trial < 200; ++trial) {
      const Eigen::Vector3d a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
      const double clearance = 0.02 + 0.1 * u(rng);
      auto excluded = [](const Eigen::Vector3d& p) { return p.x() < 0.1; };
      const SegmentClearance got = cloud->clearance(a, b, clearance, 0.01, excluded);
      std::size_t within = 0, colliding = 0;
      double best = std::numeric_limits<double>::infinity();
      for (const auto& p : points) {
        const Eigen::Vector3d q = p.cast<double>();
        if (q.x() < 0.1) continue;
        // The cloud stores floats: compare on the same values it sees.
        const double d = pointSegmentDistance(q, a, b);
        if (d >= clearance) continue;
        ++within;
        colliding += d < 0.01 ? 1 : 0;
        best = std::min(best, d);
      }
      QCOMPARE(got.pointsWithin, within);
      QCOMPARE(got.pointsColliding, colliding);
      if (within > 0) QVERIFY(std::fabs(got.minDistance - best) < 1e-9);
    }
  }

  void a_long_segment_is_sampled_within_bounds() {
    const auto cloud = ObstacleCloud::fromPoints({{50.f, 0.05f, 0.f}, {0.f, 0.f, 5.f}});
    const SegmentClearance c =
        cloud->clearance({0, 0, 0}, {100, 0, 0}, 0.1, 0.02, nullptr);
    QCOMPARE(c.pointsWithin, std::size_t(1));
    QVERIFY(std::fabs(c.along - 0.5) < 1e-6);
  }

  void binary_pcd_files_load_and_nan_points_are_dropped() {
    pcl::PointCloud<pcl::PointXYZ> cloud;
    for (int i = 0; i < 100; ++i) cloud.push_back(pcl::PointXYZ(0.01f * i, 0.5f, 0.1f));
    cloud.push_back(pcl::PointXYZ(std::nanf(""), 0.f, 0.f));
    cloud.width = static_cast<std::uint32_t>(cloud.size());
    cloud.height = 1;
    cloud.is_dense = false;
    const std::string path = kTmp + "/binary.pcd";
    QCOMPARE(pcl::io::savePCDFileBinary(path, cloud), 0);
    auto loaded = ObstacleCloud::load(path);
    QVERIFY2(loaded.ok(), loaded.error().c_str());
    QCOMPARE((*loaded)->size(), std::size_t(100));
    const SegmentClearance c = (*loaded)->clearance({0.5, 0.4, 0.1}, {0.5, 0.45, 0.1}, 0.1, 0.02,
                                                    nullptr);
    QVERIFY(c.pointsWithin > 0);
    QVERIFY(std::fabs(c.minDistance - 0.05) < 1e-6);
  }

  void a_real_stereo_cloud_loads_without_its_missing_points() {
    const std::string path = std::string(GW_DATA_DIR) + "/pcd/table_scene_mug_stereo_textured.pcd";
    pcl::PointCloud<pcl::PointXYZ> raw;
    QCOMPARE(pcl::io::loadPCDFile(path, raw), 0);
    std::size_t finite = 0;
    for (const auto& p : raw) finite += std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
    auto cloud = ObstacleCloud::load(path);
    QVERIFY2(cloud.ok(), cloud.error().c_str());
    QCOMPARE((*cloud)->size(), finite);
    QVERIFY(finite > 100000);
  }

  // Prints the time of one clearance query, a 0.5 m segment through the middle of the real scene.
  void clearance_query_in_a_real_cloud_benchmark() {
    auto cloud = ObstacleCloud::load(std::string(GW_DATA_DIR) + "/pcd/table_scene_mug_stereo_textured.pcd");
    QVERIFY(cloud.ok());
    SegmentClearance c;
    QBENCHMARK { c = (*cloud)->clearance({-0.25, 0.0, 0.75}, {0.25, 0.0, 0.75}, 0.1, 0.02, nullptr); }
    QVERIFY(c.pointsWithin > 0);
  }

  void broken_cloud_files_are_errors_that_name_the_file() {
    const std::string garbage = kTmp + "/garbage.pcd";
    QVERIFY(writeFile(garbage, "this is not a point cloud\n").ok());
    auto bad = ObstacleCloud::load(garbage);
    QVERIFY(!bad.ok());
    QVERIFY2(bad.error().find("garbage.pcd") != std::string::npos, bad.error().c_str());
    const std::string noXyz = kTmp + "/no_xyz.pcd";
    QVERIFY(writeFile(noXyz, "VERSION 0.7\nFIELDS intensity\nSIZE 4\nTYPE F\nCOUNT 1\nWIDTH 1\n"
                             "HEIGHT 1\nPOINTS 1\nDATA ascii\n1\n").ok());
    auto noFields = ObstacleCloud::load(noXyz);
    QVERIFY(!noFields.ok());
    QVERIFY2(noFields.error().find("no x, y, z") != std::string::npos, noFields.error().c_str());
    // A binary file cut short: PCL must report it, not read past the end.
    pcl::PointCloud<pcl::PointXYZ> cloud;
    for (int i = 0; i < 1000; ++i) cloud.push_back(pcl::PointXYZ(0.001f * i, 0.f, 0.f));
    const std::string cut = kTmp + "/cut.pcd";
    QCOMPARE(pcl::io::savePCDFileBinary(cut, cloud), 0);
    auto whole = readFile(cut);
    QVERIFY(whole.ok());
    QVERIFY(writeFile(cut, whole->substr(0, whole->size() - 6000)).ok());
    QVERIFY(!ObstacleCloud::load(cut).ok());
    auto missing = ObstacleCloud::load(kTmp + "/missing.pcd");
    QVERIFY(!missing.ok());
    QVERIFY(missing.error().find("no such file") != std::string::npos);
  }

  void scenes_reject_bad_input_with_a_message_data() {
    QTest::addColumn<QString>("json");
    QTest::addColumn<QString>("mentions");
    QTest::newRow("not an object") << "[1]" << "expected a JSON object";
    QTest::newRow("no objects") << R"({"image_size": [1, 1]})" << "no objects";
    QTest::newRow("no name") << R"({"objects": [{"marker_base": [0, 0, 0]}]})" << "needs a name";
    QTest::newRow("bad marker") << R"({"objects": [{"name": "a", "marker_base": [0, "x", 0]}]})"
                                << "marker_base";
    QTest::newRow("fragile text") << R"({"objects": [{"name": "a", "marker_base": [0, 0, 0], "fragile": "yes"}]})"
                                  << "fragile";
    QTest::newRow("inverted extent")
        << R"({"objects": [{"name": "a", "marker_base": [0, 0, 0], "extent_base": {"min": [1, 1, 1], "max": [0, 0, 0]}}]})"
        << "min is above max";
    QTest::newRow("zero plane") << R"({"objects": [], "table_plane_base": [0, 0, 0, 1]})" << "zero normal";
    QTest::newRow("short plane") << R"({"objects": [], "table_plane_base": [0, 0, 1]})" << "[a, b, c, d]";
    QTest::newRow("short extent") << R"({"objects": [{"name": "m", "marker_base": [0, 0, 0], "extent_base": {"min": [0, 0]}}]})"
                                  << "extent_base.min";
    QString many = R"({"objects": [)";
    for (int i = 0; i < 300; ++i) many += QString(i ? "," : "") + R"({"name": "o", "marker_base": [0, 0, 0]})";
    QTest::newRow("too many objects") << many + "]}" << "more than 256 objects";
    QTest::newRow("missing cloud") << R"({"objects": [], "cloud": "nowhere.pcd"})" << "nowhere.pcd";
  }

  void scenes_reject_bad_input_with_a_message() {
    QFETCH(QString, json);
    QFETCH(QString, mentions);
    auto scene = sceneFromJson(nlohmann::json::parse(json.toStdString()), kTmp + "/scene.json");
    QVERIFY(!scene.ok());
    QVERIFY2(QString::fromStdString(scene.error()).contains(mentions), scene.error().c_str());
  }

  void objects_without_a_marker_are_set_apart_and_names_match_loosely() {
    auto scene = sceneFromJson(nlohmann::json::parse(R"({"objects": [
        {"name": "Headphones", "marker_base": [0.1, 0.2, 0.3], "fragile": true},
        {"name": "coffee_mug", "marker_base": null},
        {"name": "red box", "marker_base": [0.5, 0.5, 0.1]}],
        "table_plane_base": [0, 0, 2, -0.2]})"),
                               "");
    QVERIFY2(scene.ok(), scene.error().c_str());
    QCOMPARE(scene->objects.size(), std::size_t(2));
    QCOMPARE(scene->notes.size(), std::size_t(1));
    QCOMPARE(scene->unmarked.size(), std::size_t(1));  // named in the prompts, never planned on
    QCOMPARE(scene->unmarked[0].name, std::string("coffee_mug"));
    QCOMPARE(scene->find("the headphone"), 0);
    QCOMPARE(scene->find("headphones"), 0);
    QCOMPARE(scene->find("box"), 1);
    QCOMPARE(scene->find("coffee mug"), -1);
    QVERIFY(std::fabs(*scene->heightAboveTable({0, 0, 0.5}) - 0.4) < 1e-12);
  }
};

GW_TEST_APPLESS_MAIN(ObstaclesTest)

}  // namespace obstacles_test

#include "obstacles_test.moc"
