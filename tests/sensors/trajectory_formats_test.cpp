// Camera trajectories in the TUM RGB-D format beside Redwood's .log: the same poses read from
// both, TUM poses matched to frames by their timestamps, and bad lines named.
#include "sensors/trajectory.h"
#include "support/test_files.h"

#include "core/numbers.h"
#include "support/test_main.h"

#include <QtTest>

#include <fstream>

namespace trajectory_formats_test {

namespace {

using gw::test::dataPath;
using gw::test::tmpPath;

// The Redwood poses as TUM lines (timestamp tx ty tz qx qy qz qw), 30 Hz from t0.
std::string tumText(const std::vector<Eigen::Isometry3d>& poses, double t0) {
  std::string text = "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n";
  for (size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Quaterniond q(poses[i].linear());
    const Eigen::Vector3d t = poses[i].translation();
    text += gw::formatFixed(t0 + double(i) / 30, 4);
    for (double x : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}) text += " " + gw::formatShortest(x);
    text += "\n";
  }
  return text;
}

}  // namespace

class TrajectoryFormatsTest : public QObject {
  Q_OBJECT

 private slots:
  void a_tum_trajectory_gives_the_same_poses_as_the_log_file() {
    auto log = gw::sensors::loadTrajectoryLog(dataPath("redwood_livingroom/trajectory.log"));
    QVERIFY2(log, log ? "" : log.error().c_str());
    const std::string path = tmpPath("redwood.tum.txt");
    gw::test::writeBytes(path, tumText(*log, 1305031102.175304));
    auto tum = gw::sensors::loadTrajectory(path, {"color/00000.jpg", "color/00001.jpg"});
    QVERIFY2(tum, tum ? "" : tum.error().c_str());
    QCOMPARE(tum->size(), log->size());
    for (size_t i = 0; i < log->size(); ++i)
      QVERIFY2(((*tum)[i].matrix() - (*log)[i].matrix()).norm() < 1e-9, qPrintable(QString("pose %1").arg(i)));
    auto same = gw::sensors::loadTrajectory(dataPath("redwood_livingroom/trajectory.log"), {});
    QVERIFY(same && same->size() == log->size());
  }

  void tum_poses_are_matched_to_frames_named_by_their_timestamps() {
    auto log = gw::sensors::loadTrajectoryLog(dataPath("redwood_livingroom/trajectory.log"));
    QVERIFY(log);
    const std::string path = tmpPath("timed.txt");
    gw::test::writeBytes(path, tumText(*log, 100.0));  // poses at 100.0000, 100.0333, ...
    // frames 4, 1 and 2 (by time), 5 ms off the poses' stamps
    auto poses = gw::sensors::loadTrajectory(path, {"rgb/100.138300.png", "rgb/100.038300.png", "rgb/100.071700.png"});
    QVERIFY2(poses, poses ? "" : poses.error().c_str());
    QCOMPARE(poses->size(), size_t(3));
    QVERIFY(((*poses)[0].matrix() - (*log)[4].matrix()).norm() < 1e-9);
    QVERIFY(((*poses)[1].matrix() - (*log)[1].matrix()).norm() < 1e-9);
    QVERIFY(((*poses)[2].matrix() - (*log)[2].matrix()).norm() < 1e-9);
    auto far = gw::sensors::loadTrajectory(path, {"rgb/101.5.png"});
    QVERIFY(!far);
    QVERIFY2(QString::fromStdString(far.error()).contains("no pose within 20 ms of frame rgb/101.5.png"), far.error().c_str());
  }

  void bad_tum_lines_are_named_data() {
    QTest::addColumn<QString>("line");
    QTest::addColumn<QString>("expected");
    QTest::newRow("seven numbers") << "1.0 0 0 0 0 0 0" << "line 2: expected 8 finite numbers";
    QTest::newRow("a word") << "1.0 0 0 zero 0 0 0 1" << "line 2: expected 8 finite numbers";
    QTest::newRow("a zero quaternion") << "1.0 0 0 0 0 0 0 0" << "line 2: the quaternion (qx qy qz qw) is not of unit length";
    QTest::newRow("nan") << "1.0 nan 0 0 0 0 0 1" << "line 2: expected 8 finite numbers";
  }
  void bad_tum_lines_are_named() {
    QFETCH(QString, line);
    QFETCH(QString, expected);
    const std::string path = tmpPath("bad.tum");
    gw::test::writeBytes(path, "0.5 0 0 0 0 0 0 1\n" + line.toStdString() + "\n");
    auto poses = gw::sensors::loadTumTrajectory(path);
    QVERIFY(!poses);
    QVERIFY2(QString::fromStdString(poses.error()).startsWith(QString::fromStdString(path + ": ")), poses.error().c_str());
    QVERIFY2(QString::fromStdString(poses.error()).contains(expected), poses.error().c_str());
  }
};

GW_TEST_APPLESS_MAIN(TrajectoryFormatsTest)

}  // namespace trajectory_formats_test

#include "trajectory_formats_test.moc"
