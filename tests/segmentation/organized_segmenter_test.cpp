// The organized tabletop segmenter on ray-cast tabletop scenes with known geometry: touching
// objects whose surfaces meet in a concave crease, or at a colour edge with a small depth step,
// are two objects; one box seen on its convex edge, or touching boxes of one colour on a small
// step, stay one; and it agrees with the Euclidean (PCL k-d tree) reference on the real scenes.
#include "segmentation/segmentation.h"
#include "sensors/pcd_input.h"
#include "support/synthetic_frames.h"
#include "support/test_main.h"

#include <QtTest>

#include <limits>
#include <numeric>

namespace organized_segmenter_test {

using namespace gw;

namespace {

// A flat quad: corner + s * e1 + t * e2 for s, t in [0, 1], in one colour (BGR).
struct Quad {
  Eigen::Vector3d corner, e1, e2;
  cv::Vec3b colour;
};

// A 640x480 camera (f = 525) 0.25 m above a table (camera y points down to it), the table
// reaching from 0.5 m to 1.25 m ahead, and the quads standing on it; each pixel sees the
// nearest surface its ray meets.
Frame rayCast(const std::vector<Quad>& objects) {
  std::vector<Quad> quads = objects;
  quads.push_back({{-0.6, 0.25, 0.5}, {1.2, 0, 0}, {0, 0, 0.75}, {150, 150, 150}});  // the table
  Frame f;
  f.K = Intrinsics{525, 525, 319.5, 239.5, 640, 480};
  f.bgr = cv::Mat(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  f.xyz = cv::Mat(480, 640, CV_32FC3);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      const Eigen::Vector3d ray((u - 319.5) / 525, (v - 239.5) / 525, 1);
      double best = std::numeric_limits<double>::infinity();
      const Quad* hit = nullptr;
      for (const Quad& q : quads) {
        // ray * t = corner + s e1 + r e2
        Eigen::Matrix3d A;
        A << ray, -q.e1, -q.e2;
        const Eigen::Vector3d x = A.colPivHouseholderQr().solve(q.corner);
        if (!(A * x).isApprox(q.corner, 1e-9) || x[0] <= 0 || x[1] < 0 || x[1] > 1 || x[2] < 0 || x[2] > 1) continue;
        if (x[0] < best) best = x[0], hit = &q;
      }
      cv::Vec3f& p = f.xyz.at<cv::Vec3f>(v, u);
      if (!hit) {
        p = cv::Vec3f(nan, nan, nan);
        continue;
      }
      const Eigen::Vector3d point = ray * best;
      p = cv::Vec3f(static_cast<float>(point.x()), static_cast<float>(point.y()), static_cast<float>(point.z()));
      f.bgr.at<cv::Vec3b>(v, u) = hit->colour;
    }
  f.source = "ray-cast scene";
  return f;
}

const cv::Vec3b kRed(40, 40, 200), kBlue(200, 60, 30);

// A face 0.15 m high standing on the table (y = 0.25), from (x0, z0) to (x1, z1).
Quad face(double x0, double z0, double x1, double z1, cv::Vec3b colour) {
  return {{x0, 0.10, z0}, {x1 - x0, 0, z1 - z0}, {0, 0.15, 0}, colour};
}

}  // namespace

class OrganizedSegmenterTest : public QObject {
  Q_OBJECT

 private slots:
  void touching_surfaces_split_or_stay_data() {
    QTest::addColumn<QVector<double>>("geometry");  // per face: x0, z0, x1, z1, colour (0 red, 1 blue)
    QTest::addColumn<int>("objects");
    QTest::addColumn<int>("euclideanObjects");
    // A panel leaning on a box: the box's front is flat, the panel comes towards the camera from
    // where they touch (a concave crease, 50 degrees). Same colour: geometry alone splits them.
    QTest::newRow("panel leaning on a box: concave crease, one colour")
        << QVector<double>{-0.15, 0.8, 0.0, 0.8, 0, 0.0, 0.8, 0.12, 0.66, 0} << 2 << 1;
    // One box seen on its edge: the faces go away from the camera on both sides (convex).
    QTest::newRow("box seen on its convex edge stays one object")
        << QVector<double>{-0.12, 0.9, 0.0, 0.8, 0, 0.0, 0.8, 0.12, 0.9, 0} << 1 << 1;
    // Two boxes side by side, the right one 1.5 cm deeper (closer than the 3 cm cluster
    // tolerance, so Euclidean clustering joins them), red and blue.
    QTest::newRow("boxes of two colours on a 1.5 cm step")
        << QVector<double>{-0.15, 0.8, 0.0, 0.8, 0, 0.0, 0.815, 0.15, 0.815, 1} << 2 << 1;
    QTest::newRow("boxes of one colour on a 1.5 cm step stay one object")
        << QVector<double>{-0.15, 0.8, 0.0, 0.8, 0, 0.0, 0.815, 0.15, 0.815, 0} << 1 << 1;
    QTest::newRow("boxes 5 cm apart in depth are two objects for both")
        << QVector<double>{-0.15, 0.8, 0.0, 0.8, 0, 0.0, 0.85, 0.15, 0.85, 0} << 2 << 2;
  }
  void touching_surfaces_split_or_stay() {
    QFETCH(QVector<double>, geometry);
    QFETCH(int, objects);
    QFETCH(int, euclideanObjects);
    std::vector<Quad> quads;
    for (int i = 0; i + 4 < geometry.size(); i += 5)
      quads.push_back(face(geometry[i], geometry[i + 1], geometry[i + 2], geometry[i + 3],
                           geometry[i + 4] > 0 ? kBlue : kRed));
    const Frame frame = rayCast(quads);
    segmentation::TabletopSegmenter organized;
    auto seg = organized.segment(frame);
    QVERIFY2(seg.ok(), seg.error().c_str());
    QCOMPARE(static_cast<int>(seg->objects.size()), objects);
    segmentation::EuclideanTabletopSegmenter euclidean;
    auto reference = euclidean.segment(frame);
    QVERIFY2(reference.ok(), reference.error().c_str());
    QCOMPARE(static_cast<int>(reference->objects.size()), euclideanObjects);
    // Split or not, the masks cover the same object pixels as the reference's.
    const auto counts = segmentation::maskPixelCounts(*seg), referenceCounts = segmentation::maskPixelCounts(*reference);
    const int total = std::accumulate(counts.begin(), counts.end(), 0);
    const int referenceTotal = std::accumulate(referenceCounts.begin(), referenceCounts.end(), 0);
    QVERIFY2(std::abs(total - referenceTotal) < referenceTotal / 20, qPrintable(QString("%1 vs %2").arg(total).arg(referenceTotal)));
  }

  void a_split_follows_the_crease() {
    const Frame frame = rayCast({face(-0.15, 0.8, 0.0, 0.8, kRed), face(0.0, 0.8, 0.12, 0.66, kRed)});
    segmentation::TabletopSegmenter segmenter;
    auto seg = segmenter.segment(frame);
    QVERIFY2(seg.ok(), seg.error().c_str());
    QCOMPARE(static_cast<int>(seg->objects.size()), 2);
    // The crease is at x = 0, z = 0.8: image column 319.5. Left of it object 1, right object 2.
    int wrong = 0, labelled = 0;
    for (int v = 0; v < 480; ++v)
      for (int u = 0; u < 640; ++u) {
        const int k = seg->labels.at<int>(v, u);
        if (k == 0 || std::abs(u - 319.5) < 6) continue;
        ++labelled;
        wrong += (u < 319.5) != (k == 1);
      }
    QVERIFY(labelled > 10000);
    QVERIFY2(wrong < labelled / 100, qPrintable(QString("%1 of %2").arg(wrong).arg(labelled)));
  }

  void organized_and_euclidean_agree_on_the_real_scenes_data() {
    QTest::addColumn<QString>("file");
    QTest::addColumn<int>("objects");
    QTest::newRow("mug") << "pcd/table_scene_mug_stereo_textured.pcd" << 1;
    QTest::newRow("milk carton and two bottles") << "pcd/milk_cartoon_all_small_clorox.pcd" << 3;
  }
  void organized_and_euclidean_agree_on_the_real_scenes() {
    QFETCH(QString, file);
    QFETCH(int, objects);
    auto frame = sensors::loadOrganizedPcd(test::sharedData(file.toStdString()));
    QVERIFY2(frame.ok(), frame.error().c_str());
    segmentation::TabletopSegmenter organized;
    segmentation::EuclideanTabletopSegmenter euclidean;
    auto a = organized.segment(*frame);
    auto b = euclidean.segment(*frame);
    QVERIFY2(a.ok() && b.ok(), a.ok() ? b.error().c_str() : a.error().c_str());
    QCOMPARE(static_cast<int>(a->objects.size()), objects);
    QCOMPARE(static_cast<int>(b->objects.size()), objects);
    const auto ca = segmentation::maskCentroids(*a), cb = segmentation::maskCentroids(*b);
    const auto na = segmentation::maskPixelCounts(*a), nb = segmentation::maskPixelCounts(*b);
    for (size_t k = 0; k < ca.size(); ++k) {
      QVERIFY2(cv::norm(ca[k] - cb[k]) < 3.0, qPrintable(QString("object %1 moved %2 px").arg(k + 1).arg(cv::norm(ca[k] - cb[k]))));
      QVERIFY2(std::abs(na[k] - nb[k]) < nb[k] / 20, qPrintable(QString("object %1: %2 vs %3 px").arg(k + 1).arg(na[k]).arg(nb[k])));
    }
  }
};

GW_TEST_APPLESS_MAIN(OrganizedSegmenterTest)

}  // namespace organized_segmenter_test

#include "organized_segmenter_test.moc"
