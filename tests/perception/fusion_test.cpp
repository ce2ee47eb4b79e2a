// RGB-D and LiDAR in one frame, on worldgen cells whose depth camera misses one object (seeds no
// other test uses): the scan fills the object's pixels, the fused frame gives it a marker within
// 1.5 cm of its true surface, the depth camera alone gives it none, every point keeps its sensor,
// and the confidence terms H3 and H4 use each sensor's noise.
#include "confidence/confidence.h"
#include "perception/perception.h"
#include "projection/fusion.h"
#include "projection/projection.h"
#include "sensors/fused_input.h"
#include "sensors/lidar_input.h"
#include "sensors/scene_description.h"
#include "support/scratch.h"
#include "support/test_main.h"
#include "worldgen/writer.h"

#include <QtTest>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <fstream>
#include <limits>

namespace fusion_test {

using namespace gw;

namespace {

struct Cell {
  std::string dir;
  nlohmann::json truth;
  sensors::SceneDescription fusedScene, depthScene;
};

// A cell of `task` and `seed` with `object` dropped out of the depth image and a LiDAR scan.
Cell makeCell(int task, std::uint64_t seed, const std::string& object) {
  Cell c;
  c.dir = test::scratchRoot() + "/cell_" + std::to_string(task) + "_" + std::to_string(seed) + "_" + object;
  worldgen::WorldgenOptions options;
  options.task = task;
  options.seed = seed;
  options.lidar = true;
  options.depthDropout = object;
  const Status st = worldgen::writeWorkCell(options, c.dir);
  if (!st) qFatal("%s", st.error().c_str());
  std::ifstream in(c.dir + "/truth.json");
  c.truth = nlohmann::json::parse(in);
  auto fused = sensors::loadSceneDescription(c.dir + "/scene_fused.json");
  if (!fused) qFatal("%s", fused.error().c_str());
  c.fusedScene = *fused;
  auto depth = sensors::loadSceneDescription(c.dir + "/scene.json");
  if (!depth) qFatal("%s", depth.error().c_str());
  c.depthScene = *depth;
  return c;
}

Frame frameOf(const sensors::SceneDescription& scene) {
  auto frame = sensors::makeFrameSource(scene)->frame(0);
  if (!frame) qFatal("%s", frame.error().c_str());
  return *frame;
}

perception::PerceptionResult perceive(const Frame& frame, const sensors::SceneDescription& scene) {
  segmentation::ObjectNaming naming;
  for (const auto& o : scene.objects) naming.known.push_back({o.label, o.name, o.fragile});
  segmentation::MaskFileSegmenter segmenter(scene.masksPath, naming);
  auto result = perception::runPerception(frame, {}, segmenter, perception::PerceptionOptions{});
  if (!result) qFatal("%s", result.error().c_str());
  return *result;
}

const markers::ObjectMarker* markerOf(const perception::PerceptionResult& r, const std::string& name) {
  for (const auto& m : r.markers)
    if (m.object.name == name) return &m;
  return nullptr;
}

const nlohmann::json& truthOf(const Cell& c, const std::string& name) {
  for (const auto& o : c.truth["objects"])
    if (o["name"] == name) return o;
  qFatal("no object %s in the truth", name.c_str());
}

// Distance from p to the nearest exact surface point of the object (one per 5 mm voxel).
double distanceToSurface(const nlohmann::json& object, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& q : object["points"])
    best = std::min(best, (Eigen::Vector3d(q[0].get<double>(), q[1].get<double>(), q[2].get<double>()) - p).norm());
  return best;
}

int labelOf(const Cell& c, const std::string& name) { return truthOf(c, name)["label"].get<int>(); }

}  // namespace

class FusionTest : public QObject {
  Q_OBJECT

 private slots:
  void the_dropped_out_object_gets_its_marker_from_the_lidar_data() {
    QTest::addColumn<int>("task");
    QTest::addColumn<int>("seed");
    QTest::addColumn<QString>("object");
    QTest::newRow("task 1 seed 7301 headphone") << 1 << 7301 << "headphone";
    QTest::newRow("task 2 seed 7302 stand") << 2 << 7302 << "stand";
    QTest::newRow("task 3 seed 7303 headphone") << 3 << 7303 << "headphone";
  }
  void the_dropped_out_object_gets_its_marker_from_the_lidar() {
    QFETCH(int, task);
    QFETCH(int, seed);
    QFETCH(QString, object);
    const std::string name = object.toStdString();
    const Cell c = makeCell(task, static_cast<std::uint64_t>(seed), name);
    QCOMPARE(c.fusedScene.kind, sensors::SceneInputKind::RgbdLidar);
    QCOMPARE(c.truth["depth_dropout"].get<std::string>(), name);

    const Frame fused = frameOf(c.fusedScene);
    QVERIFY(projection::isFusedFrame(fused));
    QVERIFY(!fused.fromLidar());  // organized: every stage sees the pixel grid
    const perception::PerceptionResult r = perceive(fused, c.fusedScene);
    const markers::ObjectMarker* m = markerOf(r, name);
    QVERIFY(m);
    QVERIFY2(m->hasMarker(), "the fused frame gives the dropped-out object no marker");
    const double d = distanceToSurface(truthOf(c, name), m->marker().base);
    qInfo("%s: marker %.4f m from its true surface (sensor %s)", name.c_str(), d,
          projection::sensorName(projection::sensorAt(r.frame, m->marker().px.x, m->marker().px.y)));
    QVERIFY2(d < 0.015, ("marker " + std::to_string(d) + " m from the true surface").c_str());
    const projection::PointSensor sensor = projection::sensorAt(r.frame, m->marker().px.x, m->marker().px.y);
    QVERIFY(sensor == projection::PointSensor::Lidar || sensor == projection::PointSensor::LidarDensified);
    // scene.json says so too.
    const nlohmann::json scene = perception::sceneJson(r, "cloud_base.pcd");
    QVERIFY(scene.contains("sensors"));
    QVERIFY(scene["sensors"]["lidar"].get<int>() > 0);
    for (const auto& o : scene["objects"])
      if (o["name"] == name) QVERIFY(o["marker_sensor"] == "lidar" || o["marker_sensor"] == "lidar_densified");

    // Without the LiDAR, the same cell's RGB-D frame has no 3D point on the object: no marker.
    const perception::PerceptionResult depthOnly = perceive(frameOf(c.depthScene), c.depthScene);
    const markers::ObjectMarker* none = markerOf(depthOnly, name);
    QVERIFY(!none || !none->hasMarker());
    // Taking the scan back out of the fused frame gives the same.
    const perception::PerceptionResult takenOut = perceive(projection::depthOnlyFrame(fused), c.depthScene);
    const markers::ObjectMarker* none2 = markerOf(takenOut, name);
    QVERIFY(!none2 || !none2->hasMarker());
    // The other objects keep their depth-camera markers.
    for (const auto& other : r.markers)
      if (other.object.name != name && other.hasMarker())
        QCOMPARE(projection::sensorAt(r.frame, other.marker().px.x, other.marker().px.y),
                 projection::PointSensor::DepthCamera);
  }

  void every_point_keeps_its_sensor() {
    const Cell c = makeCell(1, 7304, "headphone");
    const Frame depth = frameOf(c.depthScene);
    const Frame fused = frameOf(c.fusedScene);
    const cv::Mat sensors = projection::sensorMap(fused);
    const cv::Mat labels = cv::imread(c.dir + "/labels.png", cv::IMREAD_UNCHANGED);
    const int dropped = labelOf(c, "headphone");
    int lidar = 0, densified = 0, depthPoints = 0;
    for (int v = 0; v < fused.height(); ++v)
      for (int u = 0; u < fused.width(); ++u) {
        const auto s = static_cast<projection::PointSensor>(sensors.at<std::uint8_t>(v, u));
        QCOMPARE(s, projection::sensorAt(fused, u, v));
        if (depth.hasPoint(u, v)) {
          // Depth pixels are the depth camera's, unchanged.
          QCOMPARE(s, projection::PointSensor::DepthCamera);
          QCOMPARE(fused.pointCamera(u, v), depth.pointCamera(u, v));
          ++depthPoints;
          continue;
        }
        if (s == projection::PointSensor::Lidar) {
          // A scan point, traceable to its row in lidar.bin.
          const int index = fused.lidarIndex.at<int>(v, u);
          QVERIFY(index >= 0);
          ++lidar;
        } else if (s == projection::PointSensor::LidarDensified) {
          QVERIFY(fused.lidarIndex.at<int>(v, u) <= -2);
          ++densified;
        } else {
          QCOMPARE(s, projection::PointSensor::None);
          QVERIFY(!fused.hasPoint(u, v));
        }
        if (s != projection::PointSensor::None) QCOMPARE(int(labels.at<std::uint8_t>(v, u)), dropped);
      }
    qInfo("depth %d, lidar %d, densified %d pixels", depthPoints, lidar, densified);
    QVERIFY(lidar > 20);
    QVERIFY(densified > lidar);  // densification fills the gaps between the scan's rows
    // The scan points are where the scan says: fused pixel = K * (T * X) / Z of its row.
    auto scan = sensors::loadLidarScan(c.dir + "/lidar.bin");
    QVERIFY(scan.ok());
    const auto camera = projection::transformPoints(scan->points, c.fusedScene.lidarCalibration.lidarToCamera);
    for (int v = 0; v < fused.height(); ++v)
      for (int u = 0; u < fused.width(); ++u)
        if (sensors.at<std::uint8_t>(v, u) == std::uint8_t(projection::PointSensor::Lidar)) {
          const Eigen::Vector3f& p = camera[static_cast<size_t>(fused.lidarIndex.at<int>(v, u))];
          QCOMPARE(fused.pointCamera(u, v), p.cast<double>());
          QCOMPARE(int(std::lround(fused.K.project(p.cast<double>()).x())), u);
        }
    // The LiDAR-only frame of the same camera has the scan alone.
    const Frame lidarOnly = projection::lidarOnlyFrame(fused, camera);
    QVERIFY(lidarOnly.fromLidar());
    QVERIFY(!projection::isFusedFrame(lidarOnly));
  }

  // Two scan points on one pixel's ray: the pixel takes the nearer (the one the camera sees),
  // whichever the scan lists first; a pixel the depth camera has keeps its own point.
  void a_pixel_keeps_the_nearest_scan_point_and_depth_pixels_stay() {
    for (const bool nearFirst : {true, false}) {
      Frame f;
      f.K.fx = f.K.fy = 50;
      f.K.cx = 15.5, f.K.cy = 11.5;
      f.K.width = 32, f.K.height = 24;
      f.bgr = cv::Mat(24, 32, CV_8UC3, cv::Scalar(90, 90, 90));
      const float nan = std::numeric_limits<float>::quiet_NaN();
      f.xyz = cv::Mat(24, 32, CV_32FC3, cv::Scalar(nan, nan, nan));
      f.xyz.at<cv::Vec3f>(5, 5) = cv::Vec3f(0, 0, 0.8f);  // the depth camera's point at (5, 5)
      const Eigen::Vector3f ray((16 - 15.5f) / 50, (12 - 11.5f) / 50, 1);  // lands on pixel (16, 12)
      const Eigen::Vector3f nearPoint = 1.0f * ray, farPoint = 2.0f * ray;
      const Eigen::Vector3f onDepth((5 - 15.5f) / 50 * 1.5f, (5 - 11.5f) / 50 * 1.5f, 1.5f);  // on (5, 5)
      std::vector<Eigen::Vector3f> scan = nearFirst ? std::vector<Eigen::Vector3f>{nearPoint, farPoint, onDepth}
                                                    : std::vector<Eigen::Vector3f>{farPoint, nearPoint, onDepth};
      projection::FusionParams params;
      params.densifyRadius = 0;
      const auto stats = projection::fuseLidarIntoDepth(f, scan, params);
      QCOMPARE(stats.landedPoints, 3);
      QCOMPARE(stats.lidarPixels, 1);
      QCOMPARE(projection::sensorAt(f, 16, 12), projection::PointSensor::Lidar);
      QCOMPARE(f.lidarIndex.at<int>(12, 16), nearFirst ? 0 : 1);
      QVERIFY(std::abs(f.xyz.at<cv::Vec3f>(12, 16)[2] - 1.0f) < 1e-6f);
      QCOMPARE(projection::sensorAt(f, 5, 5), projection::PointSensor::DepthCamera);
      QVERIFY(std::abs(f.xyz.at<cv::Vec3f>(5, 5)[2] - 0.8f) < 1e-6f);
    }
  }

  void confidence_uses_each_sensors_noise() {
    const Cell c = makeCell(1, 7305, "headphone");
    const Frame fused = frameOf(c.fusedScene);
    segmentation::ObjectNaming naming;
    segmentation::MaskFileSegmenter segmenter(c.fusedScene.masksPath, naming);
    auto seg = segmenter.segment(fused);
    QVERIFY(seg.ok());
    const confidence::ConfidenceParams params;
    const confidence::ConfidenceMap withNoise = confidence::computeConfidence(fused, *seg, {}, params);
    // The reference computes every pixel as the depth camera's: no sensor noise in P3.
    const confidence::ConfidenceMap plain = confidence::computeConfidenceReference(fused, *seg, {}, params);
    const cv::Mat sensors = projection::sensorMap(fused);
    int lidarLower = 0, lidarCompared = 0;
    for (int v = 0; v < fused.height(); ++v)
      for (int u = 0; u < fused.width(); ++u) {
        const auto s = static_cast<projection::PointSensor>(sensors.at<std::uint8_t>(v, u));
        if (s == projection::PointSensor::None) continue;
        const double a = withNoise.entropy[2].at<double>(v, u), b = plain.entropy[2].at<double>(v, u);
        if (s == projection::PointSensor::DepthCamera) {
          // Within 1.2 m a structured-light camera's few millimetres barely move the 2 cm normaliser.
          if (fused.pointCamera(u, v).z() > 1.2) continue;  // farther, its own noise nears the 2 cm
          QVERIFY2(std::abs(a - b) < 0.02, "a depth pixel's H3 moved by more than its sensor's noise");
        } else if (b > 1e-3 && b < 0.3) {  // -P log P rising: a smaller P gives a smaller H
          ++lidarCompared;
          if (a < b - 1e-5) ++lidarLower;
        }
      }
    QVERIFY(lidarCompared > 10);
    // The LiDAR's 1 cm noise is expected spread, not doubt: P3 falls by a fifth on its pixels (H3
    // falls with it where P3 < 1/e, most of them; an H3 alone does not say which side it is on).
    QVERIFY2(lidarLower >= lidarCompared * 9 / 10, (std::to_string(lidarLower) + " of " + std::to_string(lidarCompared)).c_str());

    // H4: the tracked displacement against the motion scale plus sqrt(2) sigma of the sensor.
    Frame previous = fused;
    previous.xyz = fused.xyz.clone();
    for (int v = 0; v < previous.height(); ++v)
      for (int u = 0; u < previous.width(); ++u) previous.xyz.at<cv::Vec3f>(v, u)[2] += 0.004f;
    const std::vector<const Frame*> history{&previous};
    const confidence::ConfidenceMap moving = confidence::computeConfidence(fused, *seg, history, params);
    const cv::Mat s = confidence::meanDisplacement(fused, history);
    int checked = 0;
    for (int v = 0; v < fused.height(); ++v)
      for (int u = 0; u < fused.width(); ++u) {
        const auto sensor = static_cast<projection::PointSensor>(sensors.at<std::uint8_t>(v, u));
        if (sensor == projection::PointSensor::None || !(s.at<double>(v, u) >= 0)) continue;
        const double sigma = projection::sensorSigmaM(sensor, fused.pointCamera(u, v).z());
        const double scaled = s.at<double>(v, u) / (params.motionScale + std::sqrt(2.0) * sigma);
        QVERIFY(std::abs(moving.entropy[3].at<double>(v, u) - confidence::entropyTerm(scaled / (scaled + 1))) < 1e-5);
        ++checked;
      }
    QVERIFY(checked > 1000);
    QCOMPARE(projection::sensorSigmaM(projection::PointSensor::Lidar, 1.0), 0.01);
    QVERIFY(projection::sensorSigmaM(projection::PointSensor::DepthCamera, 2.0) >
            projection::sensorSigmaM(projection::PointSensor::DepthCamera, 1.0));
  }

  void bad_extrinsics_and_scenes_are_clear_errors() {
    const Cell c = makeCell(1, 7306, "headphone");
    // A transform that points the scan away from the camera: no point lands in the image.
    sensors::RgbdLidarPaths paths{c.dir + "/rgb.png", c.dir + "/depth.png", c.dir + "/lidar.bin", 5000,
                                  c.fusedScene.intrinsics, Eigen::Affine3d::Identity(), "test"};
    paths.lidarToCamera.translation() = Eigen::Vector3d(0, 0, -100);
    auto frame = sensors::loadRgbdLidar(paths);
    QVERIFY(!frame.ok());
    QVERIFY2(frame.error().find("lidar.bin") != std::string::npos && frame.error().find("no LiDAR point") != std::string::npos,
             frame.error().c_str());
    // A scene with lidar and neither extrinsic.
    std::ifstream in(c.dir + "/scene_fused.json");
    nlohmann::json j = nlohmann::json::parse(in);
    j["input"].erase("lidar_to_camera");
    const std::string bad = c.dir + "/bad_scene.json";
    std::ofstream(bad) << j.dump();
    auto scene = sensors::loadSceneDescription(bad);
    QVERIFY(!scene.ok());
    QVERIFY2(scene.error().find(bad) != std::string::npos && scene.error().find("lidar_to_camera") != std::string::npos,
             scene.error().c_str());
    // An extrinsic file that is not a matrix.
    const std::string file = c.dir + "/bad_extrinsic.json";
    std::ofstream(file) << R"({"lidar_to_camera": [1, 2, 3]})";
    auto T = sensors::loadLidarToCameraFile(file);
    QVERIFY(!T.ok());
    QVERIFY2(T.error().find(file) != std::string::npos, T.error().c_str());
  }
};

GW_TEST_GUILESS_MAIN(FusionTest)

}  // namespace fusion_test

#include "fusion_test.moc"
