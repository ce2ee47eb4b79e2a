// Each entropy term of the confidence against its formula on hand-made frames.
#include "confidence/confidence.h"
#include "support/synthetic_frames.h"
#include "support/test_main.h"

#include <QtTest>

#include <cmath>

namespace entropy_terms_test {

using namespace gw;

namespace {
double H(double p) { return p <= 0 || p >= 1 ? 0.0 : -p * std::log(p); }
const double kEps = 1e-6;
}  // namespace

class EntropyTermsTest : public QObject {
  Q_OBJECT

 private slots:
  void entropy_is_zero_at_the_ends_and_largest_at_one_over_e() {
    QCOMPARE(confidence::entropyTerm(0.0), 0.0);
    QCOMPARE(confidence::entropyTerm(1.0), 0.0);
    QCOMPARE(confidence::entropyTerm(2.0), 0.0);  // clamped
    QCOMPARE(confidence::entropyTerm(std::nan("")), 0.0);
    QVERIFY(std::abs(confidence::entropyTerm(std::exp(-1.0)) - std::exp(-1.0)) < 1e-12);
    QVERIFY(std::abs(confidence::entropyTerm(0.5) - 0.5 * std::log(2.0)) < 1e-12);
  }

  void weights_parse_presets_and_lists_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<bool>("ok");
    QTest::addColumn<double>("l1");
    QTest::addColumn<double>("l4");
    QTest::newRow("default") << "default" << true << 1.0 << 1.0;
    QTest::newRow("precision weights H1") << "precision" << true << 2.0 << 0.5;
    QTest::newRow("dynamic weights H4") << "dynamic" << true << 0.5 << 2.0;
    QTest::newRow("cluttered") << "cluttered" << true << 0.5 << 0.5;
    QTest::newRow("custom") << "0.1,0.2,0.3,0.4" << true << 0.1 << 0.4;
    QTest::newRow("three numbers") << "1,2,3" << false << 0.0 << 0.0;
    QTest::newRow("negative") << "1,-2,3,4" << false << 0.0 << 0.0;
    QTest::newRow("word") << "fast" << false << 0.0 << 0.0;
  }
  void weights_parse_presets_and_lists() {
    QFETCH(QString, text);
    QFETCH(bool, ok);
    QFETCH(double, l1);
    QFETCH(double, l4);
    auto w = confidence::parseWeights(text.toStdString());
    QCOMPARE(w.ok(), ok);
    if (!ok) {
      QVERIFY(!w.error().empty());
      return;
    }
    QVERIFY(std::abs(w->lambda[0] - l1) < 1e-12);
    QVERIFY(std::abs(w->lambda[3] - l4) < 1e-12);
  }

  void spatial_term_follows_distance_from_mask_centroid() {
    const Frame f = test::syntheticFrame(21, 21, [](int, int) { return 1.0; });
    // Object 1: the square 5..15 x 5..15, centroid (10, 10).
    const segmentation::Segmentation s = test::syntheticSegmentation(21, 21, 1, [](int u, int v) {
      return u >= 5 && u <= 15 && v >= 5 && v <= 15 ? 1 : 0;
    });
    const confidence::ConfidenceMap m = confidence::computeConfidence(f, s, {}, confidence::ConfidenceParams{});
    QVERIFY(std::abs(m.entropy[0].at<double>(10, 10) - 0.0) < kEps);  // at the centroid P1 = 1
    QVERIFY(std::abs(m.entropy[0].at<double>(10, 13) - H(1.0 / 4.0)) < kEps);
    QVERIFY(std::abs(m.entropy[0].at<double>(14, 13) - H(1.0 / (1.0 + 5.0))) < kEps);
    QVERIFY(std::abs(m.entropy[0].at<double>(0, 0) - std::exp(-1.0)) < kEps);  // outside every mask
  }

  void geometric_term_is_zero_at_the_centre_of_a_symmetric_window() {
    // A fronto-parallel plane: the window mean is the centre point, so D_M = 0.
    const Frame f = test::syntheticFrame(21, 21, [](int, int) { return 1.0; });
    const segmentation::Segmentation s = test::syntheticSegmentation(21, 21, 0, [](int, int) { return 0; });
    const confidence::ConfidenceMap m = confidence::computeConfidence(f, s, {}, confidence::ConfidenceParams{});
    QVERIFY(std::abs(m.entropy[1].at<double>(10, 10)) < 1e-5);
    QVERIFY(std::abs(m.entropy[2].at<double>(10, 10)) < 1e-9);  // no depth spread
  }

  void geometric_term_matches_mahalanobis_formula_at_a_corner() {
    // At the corner pixel the window is one-sided: compute D_M independently.
    const Frame f = test::syntheticFrame(9, 9, [](int u, int v) { return 1.0 + 0.003 * u + 0.001 * v * v; });
    const segmentation::Segmentation s = test::syntheticSegmentation(9, 9, 0, [](int, int) { return 0; });
    confidence::ConfidenceParams params;
    const confidence::ConfidenceMap m = confidence::computeConfidence(f, s, {}, params);
    std::vector<Eigen::Vector3d> pts;
    for (int v = 0; v <= 3; ++v)
      for (int u = 0; u <= 3; ++u) pts.push_back(f.pointCamera(u, v));
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : pts) mean += p;
    mean /= pts.size();
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
    cov /= pts.size();
    cov += params.covarianceRegularisation * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d d = f.pointCamera(0, 0) - mean;
    const double dm = std::sqrt(d.dot(cov.inverse() * d));
    QVERIFY(std::abs(m.entropy[1].at<double>(0, 0) - H(dm / params.mahalanobisMax)) < 1e-5);
  }

  void depth_term_follows_window_variance() {
    // A checkerboard of 1.00 m and 1.02 m: a 7x7 window at (10, 10) holds 25 of one, 24 of the other.
    const Frame f = test::syntheticFrame(21, 21, [](int u, int v) { return (u + v) % 2 ? 1.02 : 1.0; });
    const segmentation::Segmentation s = test::syntheticSegmentation(21, 21, 0, [](int, int) { return 0; });
    confidence::ConfidenceParams params;
    const confidence::ConfidenceMap m = confidence::computeConfidence(f, s, {}, params);
    const double p = 25.0 / 49.0, var = p * (1 - p) * 0.02 * 0.02;
    QVERIFY(std::abs(m.entropy[2].at<double>(10, 10) - H(var / params.depthVarianceMax)) < 1e-5);
  }

  void temporal_term_is_zero_for_a_single_frame() {
    const Frame f = test::syntheticFrame(11, 11, [](int, int) { return 1.0; });
    const segmentation::Segmentation s = test::syntheticSegmentation(11, 11, 0, [](int, int) { return 0; });
    const confidence::ConfidenceMap m = confidence::computeConfidence(f, s, {}, confidence::ConfidenceParams{});
    QCOMPARE(m.entropy[3].at<double>(5, 5), 0.0);
  }

  void temporal_term_follows_mean_displacement_over_frames() {
    // The surface moved 5 mm away between the frames: S = 0.005 / 0.01, P4 = S / (S + 1).
    const Frame before = test::syntheticFrame(11, 11, [](int, int) { return 1.0; });
    const Frame now = test::syntheticFrame(11, 11, [](int, int) { return 1.005; });
    const segmentation::Segmentation s = test::syntheticSegmentation(11, 11, 0, [](int, int) { return 0; });
    confidence::ConfidenceParams params;
    const confidence::ConfidenceMap m = confidence::computeConfidence(now, s, {&before}, params);
    // The reprojected pixel of the centre is the centre itself; its displacement is 5 mm.
    const double S = 0.005 / params.motionScale;
    QVERIFY(std::abs(m.entropy[3].at<double>(5, 5) - H(S / (S + 1))) < 1e-5);
  }

  void temporal_term_is_zero_for_a_static_scene_seen_by_a_moving_camera() {
    // The camera moved 2 cm to the right; the plane stayed: with poses the point is tracked.
    Frame before = test::syntheticFrame(41, 41, [](int, int) { return 1.0; });
    Frame now = test::syntheticFrame(41, 41, [](int, int) { return 1.0; });
    now.cameraToBase.translation() = Eigen::Vector3d(0.02, 0, 0);
    const segmentation::Segmentation s = test::syntheticSegmentation(41, 41, 0, [](int, int) { return 0; });
    const confidence::ConfidenceMap m = confidence::computeConfidence(now, s, {&before}, confidence::ConfidenceParams{});
    QVERIFY(m.entropy[3].at<double>(20, 20) < 1e-3);
  }

  void confidence_combines_weighted_terms() {
    const Frame f = test::syntheticFrame(21, 21, [](int u, int v) { return (u + v) % 2 ? 1.02 : 1.0; });
    const segmentation::Segmentation s = test::syntheticSegmentation(21, 21, 1, [](int u, int) { return u > 10 ? 1 : 0; });
    confidence::ConfidenceParams params;
    params.weights = *confidence::parseWeights("0.5,1.5,2,1");
    const confidence::ConfidenceMap m = confidence::computeConfidence(f, s, {}, params);
    for (const auto& px : {cv::Point(3, 3), cv::Point(15, 12), cv::Point(20, 0)}) {
      const double expected = std::exp(-(0.5 * m.entropy[0].at<double>(px) + 1.5 * m.entropy[1].at<double>(px) +
                                         2.0 * m.entropy[2].at<double>(px) + 1.0 * m.entropy[3].at<double>(px)));
      QVERIFY(std::abs(m.confidence.at<double>(px) - expected) < 1e-6);
    }
  }

  void pixels_without_a_point_have_no_confidence() {
    const Frame f = test::syntheticFrame(11, 11, [](int u, int) { return u < 3 ? std::nan("") : 1.0; });
    const segmentation::Segmentation s = test::syntheticSegmentation(11, 11, 0, [](int, int) { return 0; });
    const confidence::ConfidenceMap m = confidence::computeConfidence(f, s, {}, confidence::ConfidenceParams{});
    QVERIFY(std::isnan(m.confidence.at<double>(5, 1)));
    QVERIFY(!std::isnan(m.confidence.at<double>(5, 6)));
  }

  void few_neighbours_give_maximal_uncertainty() {
    // An isolated valid pixel: fewer than minNeighbours points in its window.
    const Frame f = test::syntheticFrame(11, 11, [](int u, int v) { return u == 5 && v == 5 ? 1.0 : std::nan(""); });
    const segmentation::Segmentation s = test::syntheticSegmentation(11, 11, 0, [](int, int) { return 0; });
    const confidence::ConfidenceMap m = confidence::computeConfidence(f, s, {}, confidence::ConfidenceParams{});
    QVERIFY(std::abs(m.entropy[1].at<double>(5, 5) - std::exp(-1.0)) < 1e-9);
    QVERIFY(std::abs(m.entropy[2].at<double>(5, 5) - std::exp(-1.0)) < 1e-9);
  }
};

GW_TEST_APPLESS_MAIN(EntropyTermsTest)

}  // namespace entropy_terms_test

#include "entropy_terms_test.moc"
