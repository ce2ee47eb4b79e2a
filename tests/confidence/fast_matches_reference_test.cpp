// The fast confidence (running window sums) equals the plain reference on real frames, for every
// term and for C, within 1e-5; and LiDAR frames get confidence exactly where scan points landed.
#include "confidence/confidence.h"
#include "sensors/lidar_input.h"
#include "sensors/pcd_input.h"
#include "support/synthetic_frames.h"
#include "support/test_main.h"

#include <QtTest>

namespace fast_matches_reference_test {

using namespace gw;

class FastMatchesReferenceTest : public QObject {
  Q_OBJECT

 private slots:
  void fast_equals_reference_on_real_clouds_data() {
    QTest::addColumn<QString>("file");
    QTest::addColumn<QString>("weights");
    QTest::addColumn<int>("radius");
    QTest::newRow("mug, default") << "pcd/table_scene_mug_stereo_textured.pcd" << "default" << 3;
    QTest::newRow("milk, precision, r=2") << "pcd/milk_cartoon_all_small_clorox.pcd" << "precision" << 2;
    QTest::newRow("milk, cluttered, r=5") << "pcd/milk_cartoon_all_small_clorox.pcd" << "cluttered" << 5;
  }
  void fast_equals_reference_on_real_clouds() {
    QFETCH(QString, file);
    QFETCH(QString, weights);
    QFETCH(int, radius);
    auto frame = sensors::loadOrganizedPcd(test::sharedData(file.toStdString()));
    QVERIFY2(frame.ok(), frame.error().c_str());
    // A mask over the middle of the image so that H1 is exercised as well.
    const segmentation::Segmentation s = test::syntheticSegmentation(frame->width(), frame->height(), 1, [](int u, int v) {
      return u > 200 && u < 400 && v > 150 && v < 300 ? 1 : 0;
    });
    confidence::ConfidenceParams params;
    params.weights = *confidence::parseWeights(weights.toStdString());
    params.windowRadius = radius;
    const confidence::ConfidenceMap fast = confidence::computeConfidence(*frame, s, {}, params);
    const confidence::ConfidenceMap ref = confidence::computeConfidenceReference(*frame, s, {}, params);
    QVERIFY(confidence::maxAbsDifference(fast.confidence, ref.confidence) <= 1e-5);
    for (int n = 0; n < 4; ++n) QVERIFY(confidence::maxAbsDifference(fast.entropy[static_cast<size_t>(n)], ref.entropy[static_cast<size_t>(n)]) <= 1e-5);
  }

  void fast_equals_reference_with_a_frame_history() {
    const Frame a = test::syntheticFrame(64, 48, [](int u, int v) { return 1.0 + 0.001 * ((u * 7 + v * 3) % 11); });
    const Frame b = test::syntheticFrame(64, 48, [](int u, int v) { return 1.002 + 0.001 * ((u * 5 + v * 3) % 13); });
    const segmentation::Segmentation s = test::syntheticSegmentation(64, 48, 1, [](int u, int) { return u > 30 ? 1 : 0; });
    const confidence::ConfidenceMap fast = confidence::computeConfidence(b, s, {&a}, confidence::ConfidenceParams{});
    const confidence::ConfidenceMap ref = confidence::computeConfidenceReference(b, s, {&a}, confidence::ConfidenceParams{});
    QVERIFY(confidence::maxAbsDifference(fast.confidence, ref.confidence) <= 1e-5);
  }

  void lidar_frame_has_confidence_only_where_scan_points_landed() {
    auto calib = sensors::loadKittiCalib(test::sharedData("kitti/000008/calib.txt"));
    QVERIFY2(calib.ok(), calib.error().c_str());
    auto frame = sensors::loadLidarCamera(test::sharedData("kitti/000008/image_2.png"),
                                 test::sharedData("kitti/000008/velodyne.bin"), *calib);
    QVERIFY2(frame.ok(), frame.error().c_str());
    const segmentation::Segmentation s = test::syntheticSegmentation(frame->width(), frame->height(), 0, [](int, int) { return 0; });
    const confidence::ConfidenceMap m = confidence::computeConfidence(*frame, s, {}, confidence::ConfidenceParams{});
    int withPoint = 0, withConfidence = 0, mismatched = 0;
    for (int v = 0; v < frame->height(); ++v)
      for (int u = 0; u < frame->width(); ++u) {
        const bool drawn = frame->lidarIndex.at<int>(v, u) >= 0;
        const double c = m.confidence.at<double>(v, u);
        withPoint += drawn;
        withConfidence += !std::isnan(c);
        if (drawn == std::isnan(c)) ++mismatched;
        if (!std::isnan(c)) QVERIFY(c > 0 && c <= 1);
      }
    QVERIFY(withPoint > 10000);
    QCOMPARE(withConfidence, withPoint);
    QCOMPARE(mismatched, 0);
  }

  // A stream computes every frame into one map: the result equals a fresh map's, whatever the map
  // held before (another frame, another kind of frame), and a map handed on is never overwritten.
  void a_reused_map_equals_a_fresh_one() {
    auto mug = sensors::loadOrganizedPcd(test::sharedData("pcd/table_scene_mug_stereo_textured.pcd"));
    QVERIFY2(mug.ok(), mug.error().c_str());
    auto calib = sensors::loadKittiCalib(test::sharedData("kitti/000008/calib.txt"));
    QVERIFY2(calib.ok(), calib.error().c_str());
    auto scan = sensors::loadLidarCamera(test::sharedData("kitti/000008/image_2.png"),
                                test::sharedData("kitti/000008/velodyne.bin"), *calib);
    QVERIFY2(scan.ok(), scan.error().c_str());
    const auto noMask = [](const Frame& f) {
      return test::syntheticSegmentation(f.width(), f.height(), 0, [](int, int) { return 0; });
    };
    const segmentation::Segmentation sm = noMask(*mug), ss = noMask(*scan);
    const confidence::ConfidenceMap freshMug = confidence::computeConfidence(*mug, sm, {}, confidence::ConfidenceParams{});
    const confidence::ConfidenceMap freshScan = confidence::computeConfidence(*scan, ss, {}, confidence::ConfidenceParams{});
    confidence::ConfidenceMap reused;
    const std::vector<const Frame*> frames = {&*scan, &*mug, &*mug, &*scan, &*scan, &*mug, &*mug};
    for (size_t i = 0; i < frames.size(); ++i) {
      const Frame* f = frames[i];
      const bool isScan = f == &*scan;
      confidence::ConfidenceMap held;  // in rounds 4 and 6 the previous frame's map is handed on
      if (i == 4 || i == 6) held = reused;
      const cv::Mat heldCopy = held.confidence.clone();
      confidence::computeConfidenceInto(*f, isScan ? ss : sm, {}, confidence::ConfidenceParams{}, reused);
      const confidence::ConfidenceMap& fresh = isScan ? freshScan : freshMug;
      QCOMPARE(confidence::maxAbsDifference(reused.confidence, fresh.confidence), 0.0);
      for (size_t n = 0; n < 4; ++n) QCOMPARE(confidence::maxAbsDifference(reused.entropy[n], fresh.entropy[n]), 0.0);
      if (!heldCopy.empty()) QCOMPARE(confidence::maxAbsDifference(held.confidence, heldCopy), 0.0);
    }
  }
};

GW_TEST_APPLESS_MAIN(FastMatchesReferenceTest)

}  // namespace fast_matches_reference_test

#include "fast_matches_reference_test.moc"
