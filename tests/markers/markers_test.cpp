// Prompt synthesis: the marker is the most confident of the 4 valid mask points nearest to the
// centroid, labels read "name [x, y, z]" in the base frame, and labels never overlap.
#include "markers/markers.h"
#include "support/synthetic_frames.h"
#include "support/test_main.h"

#include <QtTest>

#include <algorithm>

namespace markers_test {

using namespace gw;

namespace {
// A bumpy surface so that confidences differ from pixel to pixel.
Frame bumpyFrame(int w, int h) {
  return test::syntheticFrame(w, h, [](int u, int v) { return 0.8 + 0.004 * ((u * 13 + v * 7) % 5); });
}
}  // namespace

class MarkersTest : public QObject {
  Q_OBJECT

 private slots:
  void marker_is_the_most_confident_of_the_four_nearest_valid_points() {
    Frame f = bumpyFrame(60, 40);
    // Punch a hole at the centroid: the nearest valid points are then around it.
    for (int v = 18; v <= 21; ++v)
      for (int u = 28; u <= 31; ++u) f.xyz.at<cv::Vec3f>(v, u) = cv::Vec3f(NAN, NAN, NAN);
    const segmentation::Segmentation s = test::syntheticSegmentation(60, 40, 1, [](int u, int v) {
      return u >= 10 && u < 50 && v >= 5 && v < 35 ? 1 : 0;
    });
    const confidence::ConfidenceMap c = confidence::computeConfidence(f, s, {}, confidence::ConfidenceParams{});
    const auto markers = markers::synthesizeMarkers(f, s, c);
    QCOMPARE(static_cast<int>(markers.size()), 1);
    const markers::ObjectMarker& m = markers[0];
    QCOMPARE(static_cast<int>(m.candidates.size()), markers::kMarkerCandidates);
    QVERIFY(m.hasMarker());
    // Brute force: the 4 nearest valid mask pixels.
    std::vector<std::pair<double, cv::Point>> all;
    for (int v = 0; v < 40; ++v)
      for (int u = 0; u < 60; ++u)
        if (s.labels.at<int>(v, u) == 1 && f.hasPoint(u, v)) all.push_back({std::hypot(u - m.centroid.x, v - m.centroid.y), {u, v}});
    std::sort(all.begin(), all.end(), [](auto& a, auto& b) { return a.first < b.first; });
    for (size_t i = 0; i < 4; ++i) QVERIFY(std::abs(m.candidates[i].distancePx - all[i].first) < 1e-9);
    for (const auto& cand : m.candidates) QVERIFY(m.marker().confidence >= cand.confidence);
    QCOMPARE(m.marker().confidence, c.confidence.at<double>(m.marker().px));
  }

  void marker_positions_are_in_the_base_frame() {
    Frame f = bumpyFrame(30, 30);
    f.cameraToBase.translation() = Eigen::Vector3d(0.5, -0.25, 1.0);
    const segmentation::Segmentation s = test::syntheticSegmentation(30, 30, 1, [](int u, int) { return u > 15 ? 1 : 0; });
    const auto markers = markers::synthesizeMarkers(f, s, confidence::computeConfidence(f, s, {}, confidence::ConfidenceParams{}));
    const markers::MarkerCandidate& p = markers[0].marker();
    QVERIFY((p.base - (p.camera + Eigen::Vector3d(0.5, -0.25, 1.0))).norm() < 1e-12);
    char expected[96];
    std::snprintf(expected, sizeof expected, "object_1 [%.2f, %.2f, %.2f]", p.base.x(), p.base.y(), p.base.z());
    QCOMPARE(markers::markerLabel(markers[0]), std::string(expected));
  }

  void object_without_any_point_has_no_marker() {
    const Frame f = test::syntheticFrame(20, 20, [](int u, int) { return u < 10 ? 1.0 : std::nan(""); });
    const segmentation::Segmentation s = test::syntheticSegmentation(20, 20, 1, [](int u, int) { return u >= 12 ? 1 : 0; });
    const auto markers = markers::synthesizeMarkers(f, s, confidence::computeConfidence(f, s, {}, confidence::ConfidenceParams{}));
    QVERIFY(!markers[0].hasMarker());
    QCOMPARE(markers::markerLabel(markers[0]), std::string("object_1 [no 3D point]"));
    const cv::Mat image = markers::renderAnnotatedImage(f, markers);  // draws nothing for it, no crash
    QCOMPARE(image.size(), f.bgr.size());
  }

  void labels_never_overlap_even_for_crowded_objects() {
    const Frame f = bumpyFrame(640, 480);
    // Eight small objects packed in the middle of the image.
    const segmentation::Segmentation s = test::syntheticSegmentation(640, 480, 8, [](int u, int v) {
      if (v < 200 || v >= 260 || u < 240 || u >= 400) return 0;
      return (u - 240) / 20 + 1;
    });
    const auto markers = markers::synthesizeMarkers(f, s, confidence::computeConfidence(f, s, {}, confidence::ConfidenceParams{}));
    std::vector<cv::Rect> boxes;
    const cv::Mat image = markers::renderAnnotatedImage(f, markers, &boxes);
    QCOMPARE(static_cast<int>(boxes.size()), 8);
    const cv::Rect all(0, 0, image.cols, image.rows);
    for (size_t i = 0; i < boxes.size(); ++i) {
      QCOMPARE(boxes[i] & all, boxes[i]);
      for (size_t j = i + 1; j < boxes.size(); ++j) QCOMPARE((boxes[i] & boxes[j]).area(), 0);
    }
    // The marker itself is red.
    const cv::Vec3b px = image.at<cv::Vec3b>(markers[0].marker().px);
    QVERIFY(px[2] > 200 && px[1] < 50 && px[0] < 50);
  }

  void repick_takes_the_most_confident_point_near_the_new_pixel() {
    const Frame f = bumpyFrame(60, 40);
    const segmentation::Segmentation s = test::syntheticSegmentation(60, 40, 1, [](int u, int) { return u >= 10 ? 1 : 0; });
    const confidence::ConfidenceMap c = confidence::computeConfidence(f, s, {}, confidence::ConfidenceParams{});
    const auto markers = markers::synthesizeMarkers(f, s, c);
    const markers::ObjectMarker moved = markers::repickMarker(f, s, c, markers[0], cv::Point(50, 30));
    QVERIFY(moved.operatorCorrected);
    QVERIFY(moved.hasMarker());
    QVERIFY(cv::norm(moved.marker().px - cv::Point(50, 30)) <= 1.5);
    for (const auto& cand : moved.candidates) QVERIFY(moved.marker().confidence >= cand.confidence);
  }

  void heatmap_has_a_colour_bar_beside_the_image() {
    const Frame f = bumpyFrame(320, 240);
    const segmentation::Segmentation s = test::syntheticSegmentation(320, 240, 0, [](int, int) { return 0; });
    const cv::Mat heat = markers::renderConfidenceHeatmap(f, confidence::computeConfidence(f, s, {}, confidence::ConfidenceParams{}));
    QCOMPARE(heat.rows, 240);
    QVERIFY(heat.cols >= 320 + 60);
    // The bar runs from red-ish (1.0, top) to blue-ish (0.0, bottom) in TURBO.
    const cv::Vec3b top = heat.at<cv::Vec3b>(30, 320 + 20), bottom = heat.at<cv::Vec3b>(210, 320 + 20);
    QVERIFY(top[2] > top[0]);
    QVERIFY(bottom[0] > bottom[2]);
  }

  // A frame too short for the bar's ramp (12x10, as the fuzz seeds' organized cloud) gets the
  // heatmap and an empty bar area; it once asked OpenCV for a ramp of -38 rows, which threw.
  void a_frame_too_short_for_the_colour_bar_gets_the_heatmap_without_it() {
    const Frame f = bumpyFrame(12, 10);
    const segmentation::Segmentation s = test::syntheticSegmentation(12, 10, 0, [](int, int) { return 0; });
    const cv::Mat heat = markers::renderConfidenceHeatmap(f, confidence::computeConfidence(f, s, {}, confidence::ConfidenceParams{}));
    QCOMPARE(heat.rows, 10);
    QCOMPARE(heat.cols, 12 + 70);
    QCOMPARE(heat.at<cv::Vec3b>(5, 12 + 30), cv::Vec3b(40, 40, 40));
  }
};

GW_TEST_APPLESS_MAIN(MarkersTest)

}  // namespace markers_test

#include "markers_test.moc"
