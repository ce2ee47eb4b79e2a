// The built-in segmenter beyond the tabletop: room-scale cells ray-cast by worldgen's renderer with
// Kinect-like noise (a box and a chair on an office floor 2.5-3 m away, five people in a corridor
// 2-4 m away, a laptop beside a box on a floor), with and without camera_to_base; the objects come
// apart, the floor is found as the main support and the walls as scene planes. And the real
// frames the tabletop segmenter gave up on: the TUM desk at 2.4 m and the Redwood living room.
#include "perception/perception.h"
#include "projection/projection.h"
#include "segmentation/segmentation.h"
#include "sensors/file_formats.h"
#include "support/synthetic_frames.h"
#include "support/test_main.h"
#include "worldgen/render.h"

#include <QtTest>
#include <pcl/features/integral_image_normal.h>
#include <pcl/segmentation/organized_multi_plane_segmentation.h>

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <cstdlib>
#include <map>

namespace room_segmenter_test {

using namespace gw;

namespace {

using worldgen::Shape;

// The median thread CPU time of five more runs (a stream's frames: caches and heap warm).
template <class F>
double medianCpuMs(F run) {
  std::vector<double> t;
  for (int i = 0; i < 5; ++i) {
    timespec a{}, b{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &a);
    run();
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &b);
    t.push_back((b.tv_sec - a.tv_sec) * 1e3 + (b.tv_nsec - a.tv_nsec) / 1e6);
  }
  std::sort(t.begin(), t.end());
  return t[2];
}


Eigen::Isometry3d at(double x, double y, double z, double yawDeg = 0) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, z);
  t.linear() = Eigen::AngleAxisd(yawDeg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

// A camera `height` m above the floor at the base origin, looking along +x, pitched down.
Eigen::Isometry3d cameraPose(double height, double pitchDeg) {
  const double s = std::sin(pitchDeg * M_PI / 180), c = std::cos(pitchDeg * M_PI / 180);
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d(0, -1, 0);   // image right
  r.col(1) = Eigen::Vector3d(-s, 0, -c);  // image down
  r.col(2) = Eigen::Vector3d(c, 0, -s);   // ahead
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() = Eigen::Vector3d(0, 0, height);
  return t;
}

worldgen::WorkCell room(double cameraHeight, double pitchDeg) {
  worldgen::WorkCell cell;
  cell.camera.cameraToBase = cameraPose(cameraHeight, pitchDeg);
  cell.table.push_back(Shape::box(at(5, 0, -0.01), {20, 20, 0.02}, {0.55, 0.5, 0.45}));  // the floor
  return cell;
}

void addObject(worldgen::WorkCell& cell, const std::string& name, std::vector<Shape> shapes) {
  worldgen::CellObject o;
  o.name = name;
  o.label = static_cast<int>(cell.objects.size()) + 1;
  o.shapes = std::move(shapes);
  cell.objects.push_back(std::move(o));
}

struct Rendered {
  Frame frame;
  cv::Mat truth;  // CV_8U, 0 background, k = cell.objects[k-1]
};

Rendered render(const worldgen::WorkCell& cell, bool calibrated, std::uint64_t seed = 3) {
  const auto view = worldgen::renderView(cell, {true, seed});
  Rendered r;
  r.frame.K = Intrinsics{cell.camera.fx, cell.camera.fy, cell.camera.cx, cell.camera.cy, cell.camera.width, cell.camera.height};
  r.frame.bgr = view.bgr.clone();
  r.frame.xyz = projection::backProjectDepth(view.depth, r.frame.K);
  if (calibrated) {
    // The robot stands among the objects: its base on the floor under their centre.
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const auto& o : cell.objects) centre += o.shapes.front().boundCentre();
    centre /= static_cast<double>(cell.objects.size());
    Eigen::Isometry3d shift = Eigen::Isometry3d::Identity();
    shift.translation() = Eigen::Vector3d(-centre.x(), -centre.y(), 0);
    r.frame.cameraToBase = shift * cell.camera.cameraToBase;
  }
  r.frame.source = "rendered room";
  r.truth = view.labels.clone();
  return r;
}

// How many true objects the segmentation gives apart: a true object is found when one segmented
// object holds most of its visible pixels and that object is mostly this one (each segmented
// object counts for one true object at most).
int objectsApart(const segmentation::Segmentation& seg, const cv::Mat& truth, int trueObjects, QString* detail) {
  std::map<std::pair<int, int>, int> overlap;  // (true, segmented) -> pixels
  std::map<int, int> trueSize, segSize;
  for (int v = 0; v < truth.rows; ++v)
    for (int u = 0; u < truth.cols; ++u) {
      const int t = truth.at<uchar>(v, u), s = seg.labels.at<int>(v, u);
      if (t > 0) ++trueSize[t];
      if (s > 0) ++segSize[s];
      if (t > 0 && s > 0) ++overlap[{t, s}];
    }
  std::map<int, int> claimed;
  int apart = 0;
  for (int t = 1; t <= trueObjects; ++t) {
    int best = 0, bestPixels = 0;
    for (const auto& [key, n] : overlap)
      if (key.first == t && n > bestPixels) best = key.second, bestPixels = n;
    const bool found = best > 0 && bestPixels * 2 > trueSize[t] && bestPixels * 2 > segSize[best] && !claimed.count(best);
    if (found) claimed[best] = t, ++apart;
    if (detail)
      *detail += QString(" [true %1: %2 px, best %3 holds %4 of its %5]").arg(t).arg(trueSize[t]).arg(best).arg(bestPixels).arg(segSize[best]);
  }
  return apart;
}

worldgen::WorkCell office() {
  worldgen::WorkCell cell = room(1.0, 20);
  cell.table.push_back(Shape::box(at(4.6, 0, 1.5), {0.1, 8, 3}, {0.8, 0.8, 0.75}));  // the back wall
  // A storage box 2.6 m ahead, a chair 2.9 m ahead to its left.
  addObject(cell, "box", {Shape::box(at(2.6, 0.45, 0.2, 15), {0.5, 0.4, 0.4}, {0.6, 0.45, 0.25})});
  std::vector<Shape> chair;
  const Eigen::Vector3d grey(0.2, 0.2, 0.25);
  chair.push_back(Shape::box(at(2.9, -0.5, 0.45), {0.45, 0.45, 0.05}, grey));  // seat
  chair.push_back(Shape::box(at(3.1, -0.5, 0.7), {0.05, 0.45, 0.45}, grey));   // backrest
  for (double dx : {-0.2, 0.2})
    for (double dy : {-0.2, 0.2}) chair.push_back(Shape::capsule({2.9 + dx, -0.5 + dy, 0.02}, {2.9 + dx, -0.5 + dy, 0.43}, 0.02, grey));
  addObject(cell, "chair", chair);
  return cell;
}

worldgen::WorkCell corridor() {
  worldgen::WorkCell cell = room(1.5, 12);
  for (double y : {-1.6, 1.6}) cell.table.push_back(Shape::box(at(5, y, 1.5), {20, 0.1, 3}, {0.75, 0.75, 0.7}));
  const double xs[] = {2.0, 2.5, 3.0, 3.5, 4.0}, ys[] = {-0.9, 0.6, -0.2, 1.0, 0.3};
  const Eigen::Vector3d colours[] = {{0.7, 0.2, 0.2}, {0.2, 0.5, 0.7}, {0.3, 0.6, 0.3}, {0.6, 0.5, 0.2}, {0.4, 0.3, 0.6}};
  for (int i = 0; i < 5; ++i)
    addObject(cell, "person_" + std::to_string(i + 1),
              {Shape::capsule({xs[i], ys[i], 0.22}, {xs[i], ys[i], 1.5}, 0.22, colours[i])});
  return cell;
}

worldgen::WorkCell laptopBesideBox() {
  worldgen::WorkCell cell = room(1.2, 35);
  addObject(cell, "box", {Shape::box(at(1.9, 0.3, 0.15), {0.4, 0.3, 0.3}, {0.6, 0.45, 0.25})});
  Eigen::Isometry3d screen = at(1.83, -0.25, 0.13);
  screen.linear() = Eigen::AngleAxisd(-15 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d dark(0.15, 0.15, 0.17);
  addObject(cell, "laptop", {Shape::box(at(1.95, -0.25, 0.01), {0.23, 0.33, 0.02}, dark),
                             Shape::box(screen, {0.01, 0.33, 0.22}, dark)});
  return cell;
}

// A shared RGB-D frame (Kinect intrinsics, as the TUM and Redwood sets give); empty when unreadable.
Frame realFrame(const QString& colour, const QString& depth, double scale) {
  const cv::Mat bgr = cv::imread(test::sharedData(colour.toStdString()), cv::IMREAD_COLOR);
  const cv::Mat raw = cv::imread(test::sharedData(depth.toStdString()), cv::IMREAD_UNCHANGED);
  Frame f;
  if (bgr.empty() || raw.empty()) return f;
  cv::Mat metres;
  raw.convertTo(metres, CV_32F, 1.0 / scale);
  f.K = Intrinsics{525, 525, 319.5, 239.5, bgr.cols, bgr.rows};
  f.bgr = bgr;
  f.xyz = projection::backProjectDepth(metres, f.K);
  f.source = colour.toStdString();
  return f;
}

// PCL's organized multi-plane segmentation of a frame (integral-image normals, then planar regions
// of at least `minInliers` points, refined), as PCL's organized segmentation demo runs it.
struct PclPlane {
  Eigen::Vector4d plane;  // unit normal towards the camera, n.p + d = 0
  Eigen::Vector3d centroid;
  size_t inliers = 0;
};
std::vector<PclPlane> pclPlanes(const Frame& f, unsigned minInliers) {
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>(static_cast<std::uint32_t>(f.width()),
                                                                static_cast<std::uint32_t>(f.height()));
  cloud->is_dense = false;
  for (int v = 0; v < f.height(); ++v)
    for (int u = 0; u < f.width(); ++u) {
      const cv::Vec3f& p = f.xyz.at<cv::Vec3f>(v, u);
      (*cloud)(static_cast<std::uint32_t>(u), static_cast<std::uint32_t>(v)) = pcl::PointXYZ(p[0], p[1], p[2]);
    }
  auto normals = pcl::make_shared<pcl::PointCloud<pcl::Normal>>();
  pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setNormalEstimationMethod(ne.COVARIANCE_MATRIX);
  ne.setMaxDepthChangeFactor(0.02f);
  ne.setNormalSmoothingSize(20.0f);
  ne.setInputCloud(cloud);
  ne.compute(*normals);
  pcl::OrganizedMultiPlaneSegmentation<pcl::PointXYZ, pcl::Normal, pcl::Label> mps;
  mps.setMinInliers(minInliers);
  mps.setAngularThreshold(3.0 * M_PI / 180.0);
  mps.setDistanceThreshold(0.03);
  mps.setInputNormals(normals);
  mps.setInputCloud(cloud);
  std::vector<pcl::PlanarRegion<pcl::PointXYZ>, Eigen::aligned_allocator<pcl::PlanarRegion<pcl::PointXYZ>>> regions;
  mps.segmentAndRefine(regions);
  std::vector<PclPlane> out;
  for (const auto& r : regions) {
    Eigen::Vector4d c = r.getCoefficients().cast<double>();
    c /= c.head<3>().norm();
    if (c[3] < 0) c = -c;
    out.push_back({c, r.getCentroid().cast<double>(), r.getCount()});
  }
  return out;
}

// The angle (degrees) between PCL's plane and ours, and how far PCL's region's centroid lies from
// ours (where the regions are, rather than at the camera, whose distances a small tilt changes).
std::pair<double, double> planeGap(const PclPlane& theirs, const Eigen::Vector4d& ours) {
  const double cosine = std::clamp(theirs.plane.head<3>().dot(ours.head<3>()), -1.0, 1.0);
  return {std::acos(cosine) * 180 / M_PI, std::abs(ours.head<3>().dot(theirs.centroid) + ours[3])};
}

}  // namespace

class RoomSegmenterTest : public QObject {
  Q_OBJECT

 private slots:
  void room_scale_objects_come_apart_data() {
    QTest::addColumn<int>("scene");
    QTest::addColumn<bool>("calibrated");
    QTest::addColumn<int>("needed");
    QTest::addColumn<double>("reach");  // the arm's, for the default workspace when calibrated
    QTest::newRow("office: box and chair, uncalibrated") << 0 << false << 2 << 1.0;
    QTest::newRow("office: box and chair, calibrated") << 0 << true << 2 << 1.0;
    QTest::newRow("corridor: five people, uncalibrated") << 1 << false << 4 << 1.0;
    QTest::newRow("corridor: five people, calibrated, 1.5 m reach") << 1 << true << 4 << 1.5;
    QTest::newRow("laptop beside a box, uncalibrated") << 2 << false << 2 << 1.0;
    QTest::newRow("laptop beside a box, calibrated") << 2 << true << 2 << 1.0;
  }
  void room_scale_objects_come_apart() {
    QFETCH(int, scene);
    QFETCH(bool, calibrated);
    QFETCH(int, needed);
    QFETCH(double, reach);
    const worldgen::WorkCell cell = scene == 0 ? office() : scene == 1 ? corridor() : laptopBesideBox();
    const Rendered r = render(cell, calibrated);
    segmentation::TabletopParams params;
    params.reachM = reach;
    segmentation::TabletopSegmenter segmenter(params);
    auto seg = segmenter.segment(r.frame);
    qInfo("segmentation %.1f ms (thread CPU time, median of 5 warm runs), %zu objects",
          medianCpuMs([&] { (void)segmenter.segment(r.frame); }), seg.ok() ? seg->objects.size() : size_t(0));
    QVERIFY2(seg.ok(), seg.error().c_str());
    if (std::getenv("GW_TEST_DUMP")) {
      cv::Mat a, b;
      seg->labels.convertTo(a, CV_8U, 40);
      r.truth.convertTo(b, CV_8U, 40);
      cv::imwrite(std::string(std::getenv("GW_TEST_DUMP")) + "/seg" + std::to_string(scene) + ".png", a);
      cv::imwrite(std::string(std::getenv("GW_TEST_DUMP")) + "/truth" + std::to_string(scene) + ".png", b);
      cv::imwrite(std::string(std::getenv("GW_TEST_DUMP")) + "/rgb" + std::to_string(scene) + ".png", r.frame.bgr);
    }
    QString detail;
    const int apart = objectsApart(*seg, r.truth, static_cast<int>(cell.objects.size()), &detail);
    if (scene == 1) {
      perception::retainFreedMemoryForStreams();
      perception::PerceptionResult result;
      const auto frameRun = [&] { QVERIFY(perception::runPerceptionInto(r.frame, {}, segmenter, perception::PerceptionOptions{}, result).ok()); };
      frameRun();
      qInfo("whole frame %.1f ms (thread CPU time, median of 5 warm runs)", medianCpuMs(frameRun));
    }
    QVERIFY2(apart >= needed, qPrintable(QString("%1 of %2 apart, %3 segmented:").arg(apart).arg(cell.objects.size()).arg(seg->objects.size()) + detail));
    // The floor is the main support, and it is in the scene context.
    QVERIFY(seg->tablePlaneCamera.has_value());
    const Eigen::Vector3d upCamera = cell.camera.cameraToBase.linear().transpose() * Eigen::Vector3d::UnitZ();
    QVERIFY2(seg->tablePlaneCamera->head<3>().dot(upCamera) > 0.98, "the main support is not the floor");
    const double floorFromCamera = (*seg->tablePlaneCamera)[3];
    QVERIFY2(std::abs(floorFromCamera - cell.camera.cameraToBase.translation().z()) < 0.05,
             qPrintable(QString("floor %1 m below the camera").arg(floorFromCamera)));
    bool floorListed = false;
    for (const auto& p : seg->planes) floorListed = floorListed || (p.support && p.objects > 0);
    QVERIFY(floorListed);
    QCOMPARE(seg->workspace.has_value(), calibrated);
  }

  void walls_are_scene_planes_not_objects() {
    const Rendered r = render(corridor(), false);
    segmentation::TabletopSegmenter segmenter;
    auto seg = segmenter.segment(r.frame);
    QVERIFY2(seg.ok(), seg.error().c_str());
    int walls = 0;
    for (const auto& p : seg->planes) walls += p.support ? 0 : 1;
    QVERIFY2(walls >= 2, qPrintable(QString("%1 walls among %2 planes").arg(walls).arg(seg->planes.size())));
    // No segmented pixel lies on a wall or the floor (truth 0 there).
    int onScene = 0, labelled = 0;
    for (int v = 0; v < r.truth.rows; ++v)
      for (int u = 0; u < r.truth.cols; ++u)
        if (seg->labels.at<int>(v, u) > 0) ++labelled, onScene += r.truth.at<uchar>(v, u) == 0;
    QVERIFY2(onScene < labelled / 10, qPrintable(QString("%1 of %2 labelled pixels are walls or floor").arg(onScene).arg(labelled)));
  }

  void a_workspace_box_keeps_only_what_is_inside() {
    const worldgen::WorkCell cell = office();
    const Rendered r = render(cell, true);
    segmentation::TabletopParams params;
    // The base frame (under the objects' centre): the box stands at y = +0.47, the chair at y = -0.47.
    params.workspace = segmentation::WorkspaceBox{{-1.0, 0.1, -0.1}, {1.0, 1.0, 1.5}};
    segmentation::TabletopSegmenter segmenter(params);
    auto seg = segmenter.segment(r.frame);
    QVERIFY2(seg.ok(), seg.error().c_str());
    QCOMPARE(static_cast<int>(seg->objects.size()), 1);
    QVERIFY(objectsApart(*seg, r.truth, 2, nullptr) == 1);
    params.workspace = segmentation::WorkspaceBox{{-3, -3, -0.1}, {-2, -2, 1}};
    auto none = segmentation::TabletopSegmenter(params).segment(r.frame);
    QVERIFY(!none.ok());
    QVERIFY2(none.error().find("inside the workspace") != std::string::npos, none.error().c_str());
  }

  void parse_workspace() {
    auto box = segmentation::parseWorkspace("-0.5,-0.6,0,0.5,0.6,1.2");
    QVERIFY2(box.ok(), box.error().c_str());
    QCOMPARE(box->min.y(), -0.6);
    QCOMPARE(box->max.z(), 1.2);
    QVERIFY(!segmentation::parseWorkspace("1,2,3").ok());
    QVERIFY(!segmentation::parseWorkspace("0,0,0,1,1,x").ok());
    auto inverted = segmentation::parseWorkspace("1,0,0,0,1,1");
    QVERIFY(!inverted.ok());
    QVERIFY2(inverted.error().find("minimum") != std::string::npos, inverted.error().c_str());
  }

  // The real frames the tabletop segmenter refused ("nothing stands on the table within 1.3 m").
  void real_rooms_give_objects_data() {
    QTest::addColumn<QString>("colour");
    QTest::addColumn<QString>("depth");
    QTest::addColumn<double>("scale");
    QTest::addColumn<int>("minObjects");
    QTest::newRow("TUM desk") << "tum/TUM_color.png" << "tum/TUM_depth.png" << 5000.0 << 2;
    QTest::newRow("Redwood living room") << "redwood_livingroom/color/00000.jpg" << "redwood_livingroom/depth/00000.png" << 1000.0 << 2;
  }
  void real_rooms_give_objects() {
    QFETCH(QString, colour);
    QFETCH(QString, depth);
    QFETCH(double, scale);
    QFETCH(int, minObjects);
    const Frame f = realFrame(colour, depth, scale);
    QVERIFY(!f.xyz.empty());
    segmentation::TabletopSegmenter segmenter;
    auto seg = segmenter.segment(f);
    qInfo("segmentation %.1f ms (thread CPU time, median of 5 warm runs), %zu objects",
          medianCpuMs([&] { (void)segmenter.segment(f); }), seg.ok() ? seg->objects.size() : size_t(0));
    QVERIFY2(seg.ok(), seg.error().c_str());
    QVERIFY2(static_cast<int>(seg->objects.size()) >= minObjects, qPrintable(QString("%1 objects").arg(seg->objects.size())));
    QVERIFY(seg->tablePlaneCamera.has_value());
    for (int n : segmentation::maskPixelCounts(*seg)) QVERIFY(n > 0);
    // The whole frame as perceive runs it (what bench perceive times on a PCD).
    perception::retainFreedMemoryForStreams();
    perception::PerceptionResult result;
    const auto frameRun = [&] {
      QVERIFY(perception::runPerceptionInto(f, {}, segmenter, perception::PerceptionOptions{}, result).ok());
    };
    frameRun();
    qInfo("whole frame %.1f ms (thread CPU time, median of 5 warm runs), %zu markers", medianCpuMs(frameRun), result.markers.size());
  }

  // Our planes measured against PCL's OrganizedMultiPlaneSegmentation on the same frames: every
  // large plane PCL finds (a twentieth of the frame's points or more: floors, walls, a desk) is
  // one of ours (normals within 5 degrees, PCL's region's centroid within 4 cm of our plane).
  // PCL misses some of ours (its normals fail on a floor seen at a grazing angle 2-4 m away, a
  // cluttered desk breaks into small regions): printed with the counts and both times.
  void planes_match_pcl_organized_multi_plane_segmentation_data() {
    QTest::addColumn<int>("scene");  // 0, 1: the rendered office and corridor; 2, 3: TUM desk, Redwood
    QTest::newRow("office (rendered)") << 0;
    QTest::newRow("corridor (rendered)") << 1;
    QTest::newRow("TUM desk") << 2;
    QTest::newRow("Redwood living room") << 3;
  }
  void planes_match_pcl_organized_multi_plane_segmentation() {
    QFETCH(int, scene);
    const Frame f = scene == 0 ? render(office(), false).frame
                    : scene == 1 ? render(corridor(), false).frame
                    : scene == 2 ? realFrame("tum/TUM_color.png", "tum/TUM_depth.png", 5000.0)
                                 : realFrame("redwood_livingroom/color/00000.jpg", "redwood_livingroom/depth/00000.png", 1000.0);
    QVERIFY(!f.xyz.empty());
    int valid = 0;
    for (int v = 0; v < f.height(); ++v)
      for (int u = 0; u < f.width(); ++u) valid += f.xyz.at<cv::Vec3f>(v, u)[2] == f.xyz.at<cv::Vec3f>(v, u)[2] ? 1 : 0;
    const unsigned large = static_cast<unsigned>(valid / 20);
    segmentation::TabletopSegmenter segmenter;
    auto seg = segmenter.segment(f);
    QVERIFY2(seg.ok(), seg.error().c_str());
    const std::vector<PclPlane> theirs = pclPlanes(f, large);
    const double oursMs = medianCpuMs([&] { (void)segmenter.segment(f); });
    const double theirsMs = medianCpuMs([&] { (void)pclPlanes(f, large); });
    QString report;
    for (const auto& o : seg->planes)
      report += QString(" [ours: %1 %2 cells %3 m2, n %4 %5 %6 d %7]").arg(o.support ? "support" : "other").arg(o.cells).arg(o.areaM2, 0, 'f', 2)
                    .arg(o.planeCamera[0], 0, 'f', 2).arg(o.planeCamera[1], 0, 'f', 2).arg(o.planeCamera[2], 0, 'f', 2).arg(o.planeCamera[3], 0, 'f', 2);
    for (const auto& t : theirs)
      report += QString(" [PCL: %1 points, n %2 %3 %4 d %5]").arg(t.inliers)
                    .arg(t.plane[0], 0, 'f', 2).arg(t.plane[1], 0, 'f', 2).arg(t.plane[2], 0, 'f', 2).arg(t.plane[3], 0, 'f', 2);
    for (const auto& t : theirs) {
      double bestAngle = 180, bestDistance = 1e9;
      for (const auto& o : seg->planes) {
        const auto [angle, distance] = planeGap(t, o.planeCamera);
        if (angle < 5 && distance < bestDistance) bestAngle = angle, bestDistance = distance;
      }
      report += QString(" [PCL's plane of %1 points: ours within %2 deg, %3 m]").arg(t.inliers).arg(bestAngle, 0, 'f', 1).arg(bestDistance, 0, 'f', 3);
      QVERIFY2(bestAngle < 5 && bestDistance < 0.04, qPrintable("a large PCL plane we miss:" + report));
    }
    int onlyOurs = 0;
    for (const auto& o : seg->planes) {
      bool found = false;
      for (const auto& t : theirs) {
        const auto [angle, distance] = planeGap(t, o.planeCamera);
        found = found || (angle < 5 && distance < 0.04);
      }
      onlyOurs += found ? 0 : 1;
    }
    report += QString(" [%1 of ours not among PCL's]").arg(onlyOurs);
    qInfo("PCL OrganizedMultiPlaneSegmentation: %zu planes of >= %u points in %.1f ms; ours: %zu planes (%d supports) in %.1f ms "
          "(whole segmenter, thread CPU, median of 5)%s",
          theirs.size(), large, theirsMs, seg->planes.size(),
          static_cast<int>(std::count_if(seg->planes.begin(), seg->planes.end(), [](const auto& p) { return p.support; })),
          oursMs, qPrintable(report));
  }
};

GW_TEST_APPLESS_MAIN(RoomSegmenterTest)

}  // namespace room_segmenter_test

#include "room_segmenter_test.moc"
