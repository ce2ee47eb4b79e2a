// LiDAR confidence values against a hand computation (confidence.h's definitions). The scan is a
// 4 x 4 grid of 16 points, so with the default k = 16 every point's neighbourhood is the whole
// scan: one mean and one population covariance, worked out below from the coordinates alone.
//   x, y in {-0.03, -0.01, 0.01, 0.03} m; z = 1.00 where (i + j) is even, 1.02 where odd.
//   mean (0, 0, 1.01); var x = var y = (0.0009 + 0.0001 + 0.0001 + 0.0009) / 4 = 5e-4 m^2;
//   var z = 0.01^2 = 1e-4 m^2; every covariance off the diagonal is 0 (the checkerboard's signs
//   cancel row by row). So P3 = 1e-4 / 4e-4 = 0.25 for every point, and for a point at
//   (x, y, z): D_M^2 = x^2/(5e-4 + r) + y^2/(5e-4 + r) + (z - 1.01)^2/(1e-4 + r), r = 1e-6.
#include "confidence/confidence.h"
#include "support/synthetic_frames.h"
#include "support/test_main.h"

#include <QtTest>

#include <cmath>

namespace lidar_confidence_test {

using namespace gw;

namespace {

double H(double p) { return p <= 0 || p >= 1 ? 0.0 : -p * std::log(p); }
const double kMaxH = std::exp(-1.0);

// A LiDAR frame whose scan point i is drawn at pixel (2i, 1) (the loader's projection does not
// matter to the terms: they read the scan and the pixel's index into it).
Frame lidarFrame(const std::vector<Eigen::Vector3f>& points) {
  Frame f = test::syntheticFrame(40, 3, [](int, int) { return std::nan(""); });
  f.lidarCamera = points;
  f.lidarIndex = cv::Mat(3, 40, CV_32S, cv::Scalar(-1));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const int u = 2 * static_cast<int>(i);
    f.lidarIndex.at<int>(1, u) = static_cast<int>(i);
    f.xyz.at<cv::Vec3f>(1, u) = cv::Vec3f(points[i].x(), points[i].y(), points[i].z());
  }
  return f;
}

const double kCoord[4] = {-0.03, -0.01, 0.01, 0.03};

std::vector<Eigen::Vector3f> grid(double dz = 0.0, double dx = 0.0) {
  std::vector<Eigen::Vector3f> out;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i)
      out.emplace_back(static_cast<float>(kCoord[i] + dx), static_cast<float>(kCoord[j]),
                       static_cast<float>(((i + j) % 2 ? 1.02 : 1.00) + dz));
  return out;
}

segmentation::Segmentation noMasks(const Frame& f) {
  return test::syntheticSegmentation(f.width(), f.height(), 0, [](int, int) { return 0; });
}

}  // namespace

class LidarConfidenceTest : public QObject {
  Q_OBJECT

 private slots:
  void depth_and_geometric_terms_match_the_hand_computation() {
    const Frame f = lidarFrame(grid());
    QVERIFY(f.fromLidar());
    const confidence::ConfidenceParams params;  // k 16, min 5, D_max 4, sigma_max 4e-4, r 1e-6
    QCOMPARE(params.knn, 16);
    const confidence::ConfidenceMap m = confidence::computeConfidence(f, noMasks(f), {}, params);
    const double r = 1e-6;
    const double h3 = H(1e-4 / 4e-4);  // 0.25 * ln 4 = 0.34657...
    QVERIFY(std::abs(h3 - 0.25 * std::log(4.0)) < 1e-12);
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) {
        const int k = 4 * j + i;
        const double x = kCoord[i], y = kCoord[j], dz = (i + j) % 2 ? 0.01 : -0.01;
        const double dm = std::sqrt(x * x / (5e-4 + r) + y * y / (5e-4 + r) + dz * dz / (1e-4 + r));
        const double h2 = H(dm / 4.0);
        const int u = 2 * k;
        const QByteArray where = QByteArray("point ") + QByteArray::number(k);
        QVERIFY2(std::abs(m.entropy[2].at<double>(1, u) - h3) < 1e-5, where);
        QVERIFY2(std::abs(m.entropy[1].at<double>(1, u) - h2) < 1e-5, where);
        QCOMPARE(m.entropy[0].at<double>(1, u), kMaxH);  // outside every mask
        QCOMPARE(m.entropy[3].at<double>(1, u), 0.0);    // a single frame
        const double c = std::exp(-(kMaxH + h2 + h3));
        QVERIFY2(std::abs(m.confidence.at<double>(1, u) - c) < 1e-5, where);
      }
    // The corner point by hand: D_M^2 = 2 * 9e-4/5.01e-4 + 1e-4/1.01e-4 = 4.58291..., D_M 2.14077.
    const double corner = std::sqrt(2 * 9e-4 / 5.01e-4 + 1e-4 / 1.01e-4);
    QVERIFY(std::abs(corner - 2.14077) < 1e-5);
    QVERIFY(std::abs(m.entropy[1].at<double>(1, 0) - H(corner / 4)) < 1e-5);
    // Pixels without a scan point have no terms at all.
    QVERIFY(std::isnan(m.confidence.at<double>(0, 0)));
    QVERIFY(std::isnan(m.entropy[2].at<double>(1, 1)));
  }

  void the_depth_term_reads_the_camera_z_variance_only() {
    // Spread the grid ten times wider in x: var x changes, var z does not, so H3 stays.
    std::vector<Eigen::Vector3f> wide = grid();
    for (auto& p : wide) p.x() *= 10;
    const Frame f = lidarFrame(wide);
    const confidence::ConfidenceMap m = confidence::computeConfidence(f, noMasks(f), {}, confidence::ConfidenceParams{});
    for (int k = 0; k < 16; ++k) QVERIFY(std::abs(m.entropy[2].at<double>(1, 2 * k) - H(0.25)) < 1e-5);
  }

  void too_few_neighbours_give_the_largest_terms() {
    const std::vector<Eigen::Vector3f> all = grid();
    const std::vector<Eigen::Vector3f> four(all.begin(), all.begin() + 4);
    const Frame f = lidarFrame(four);  // 4 points < minNeighbours 5
    const confidence::ConfidenceMap m = confidence::computeConfidence(f, noMasks(f), {}, confidence::ConfidenceParams{});
    for (int k = 0; k < 4; ++k) {
      QCOMPARE(m.entropy[1].at<double>(1, 2 * k), kMaxH);
      QCOMPARE(m.entropy[2].at<double>(1, 2 * k), kMaxH);
    }
  }

  void the_temporal_term_follows_a_point_within_the_gate_only() {
    const Frame now = lidarFrame(grid());
    // Every point 5 mm away in the previous scan: S = 0.005 / 0.01 = 0.5, P4 = 0.5 / 1.5 = 1/3.
    const Frame near = lidarFrame(grid(0.0, 0.005));
    // The previous scan a metre off: past the 0.5 m gate, no counterpart, H4 = e^-1.
    const Frame far = lidarFrame(grid(0.0, 1.0));
    const confidence::ConfidenceParams params;
    const confidence::ConfidenceMap tracked = confidence::computeConfidence(now, noMasks(now), {&near}, params);
    const confidence::ConfidenceMap lost = confidence::computeConfidence(now, noMasks(now), {&far}, params);
    for (int k = 0; k < 16; ++k) {
      QVERIFY2(std::abs(tracked.entropy[3].at<double>(1, 2 * k) - H(1.0 / 3.0)) < 1e-4,
               QByteArray::number(tracked.entropy[3].at<double>(1, 2 * k)));
      QCOMPARE(lost.entropy[3].at<double>(1, 2 * k), kMaxH);
    }
  }
};

GW_TEST_APPLESS_MAIN(LidarConfidenceTest)

}  // namespace lidar_confidence_test

#include "lidar_confidence_test.moc"
