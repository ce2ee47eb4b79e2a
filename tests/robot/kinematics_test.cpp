// The Panda's kinematic model: forward kinematics against the modified-DH matrices multiplied
// out here with Eigen, IK round trips, unreachable targets, the URDF path on
// resources/robots/panda.urdf, and the verifier's reachability hook.
#include "core/files.h"
#include "plan/plan.h"
#include "plan/scene.h"
#include "plan/verifier.h"
#include "robot/arm_model.h"
#include "support/scratch.h"
#include "support/test_main.h"

#include <QtTest>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>
#include <memory>
#include <random>

namespace kinematics_test {

using namespace gw;
using namespace gw::robot;

namespace {

constexpr double kPi = 3.14159265358979323846;
const std::string kTmp = gw::test::scratchDir();
const std::string kPandaUrdf = std::string(GW_SOURCE_DIR) + "/resources/robots/panda.urdf";

// Craig's modified DH link transform, as the product of its four elementary motions.
Eigen::Matrix4d modifiedDh(double a, double alpha, double d, double theta) {
  const Eigen::Affine3d t = Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()) *
                            Eigen::Translation3d(a, 0, 0) *
                            Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()) *
                            Eigen::Translation3d(0, 0, d);
  return t.matrix();
}

// The Panda's TCP from Franka's table, independent of KDL.
Eigen::Matrix4d pandaByHand(const Eigen::VectorXd& q) {
  const double a[7] = {0, 0, 0, 0.0825, -0.0825, 0, 0.088};
  const double d[7] = {0.333, 0, 0.316, 0, 0.384, 0, 0};
  const double alpha[7] = {0, -kPi / 2, kPi / 2, kPi / 2, -kPi / 2, kPi / 2, kPi / 2};
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 7; ++i) t = t * modifiedDh(a[i], alpha[i], d[i], q[i]);
  t = t * modifiedDh(0, 0, 0.107, 0);        // flange
  t = t * modifiedDh(0, 0, 0, -kPi / 4);     // hand
  return t * modifiedDh(0, 0, 0.1034, 0);    // fingertip centre
}

Eigen::VectorXd randomJoints(const ArmModel& m, std::mt19937& rng) {
  Eigen::VectorXd q(m.joints());
  for (int j = 0; j < m.joints(); ++j)
    q[j] = std::uniform_real_distribution<double>(m.lowerLimits()[j], m.upperLimits()[j])(rng);
  return q;
}

double maxDifference(const Eigen::Isometry3d& a, const Eigen::Matrix4d& b) {
  return (a.matrix() - b).cwiseAbs().maxCoeff();
}

double orientationError(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

std::string writeTmp(const std::string& name, const std::string& text) {
  const std::string path = kTmp + "/" + name;
  const Status st = writeFile(path, text);
  return st ? path : "";
}

}  // namespace

class KinematicsTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() { QVERIFY(ensureDirectory(kTmp).ok()); }

  void forward_kinematics_match_the_dh_table_multiplied_by_hand_data() {
    QTest::addColumn<QVector<double>>("q");
    QTest::newRow("zero") << QVector<double>{0, 0, 0, 0, 0, 0, 0};
    QTest::newRow("home") << QVector<double>{0, -kPi / 4, 0, -3 * kPi / 4, 0, kPi / 2, kPi / 4};
    QTest::newRow("bent") << QVector<double>{0.3, 0.5, -0.7, -1.9, 1.1, 2.2, -0.4};
  }

  void forward_kinematics_match_the_dh_table_multiplied_by_hand() {
    QFETCH(QVector<double>, q);
    const ArmModel panda = ArmModel::panda();
    const Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(q.data(), q.size());
    QVERIFY(maxDifference(panda.forward(v), pandaByHand(v)) < 1e-12);
  }

  void all_joints_at_zero_put_the_tcp_above_the_base_pointing_down() {
    const ArmModel panda = ArmModel::panda();
    const Eigen::Isometry3d tcp = panda.forward(Eigen::VectorXd::Zero(7));
    // Franka's figure for the zero pose: flange at x = 0.088, z = 0.333 + 0.316 + 0.384 - 0.107.
    QVERIFY((tcp.translation() - Eigen::Vector3d(0.088, 0, 0.926 - 0.1034)).norm() < 1e-12);
    QVERIFY((tcp.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm() < 1e-12);
  }

  void the_home_pose_is_a_top_down_grasp_within_the_limits() {
    const ArmModel panda = ArmModel::panda();
    QVERIFY(panda.withinLimits(panda.home()));
    const Eigen::Isometry3d tcp = panda.forward(panda.home());
    QVERIFY(maxDifference(tcp, pandaByHand(panda.home())) < 1e-12);
    const Eigen::Isometry3d topDown = toolPose(tcp.translation(), Eigen::Matrix3d::Identity());
    QVERIFY(orientationError(tcp.linear(), topDown.linear()) < 1e-9);
    QCOMPARE(panda.joints(), 7);
    QCOMPARE(panda.linkFrames(panda.home()).size(), panda.linkNames().size());
    QVERIFY(panda.linkFrames(panda.home()).back().isApprox(tcp, 1e-12));
  }

  void ik_round_trips_on_random_poses_within_the_limits() {
    // Pure kinematics: without the table and base keep-out, every pose FK gives must come back.
    ArmModel panda = ArmModel::panda();
    panda.setWorkspace(Workspace{std::nullopt, 0, 0});
    std::mt19937 rng(11);
    double worstPosition = 0, worstOrientation = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int trial = 0; trial < 200; ++trial) {
      const Eigen::Isometry3d target = panda.forward(randomJoints(panda, rng));
      const auto q = panda.inverse(target, panda.home());
      QVERIFY2(q.ok(), q.error().c_str());
      QVERIFY(panda.withinLimits(*q));
      const Eigen::Isometry3d got = panda.forward(*q);
      worstPosition = std::max(worstPosition, (got.translation() - target.translation()).norm());
      worstOrientation = std::max(worstOrientation, orientationError(got.linear(), target.linear()));
    }
    const double ms = std::chrono::duration<double, std::milli>(
                          std::chrono::steady_clock::now() - t0).count();
    QVERIFY(worstPosition < 1e-4);
    QVERIFY(worstOrientation < 1e-3);
    qInfo("IK: 200 random poses solved, %.3f ms each on average, worst errors %.2e m, %.2e rad",
          ms / 200, worstPosition, worstOrientation);
  }

  void random_poses_under_the_table_or_in_the_base_are_refused() {
    const ArmModel panda = ArmModel::panda();
    std::mt19937 rng(11);
    int refused = 0;
    for (int trial = 0; trial < 200; ++trial) {
      const Eigen::Isometry3d target = panda.forward(randomJoints(panda, rng));
      const Eigen::Vector3d p = target.translation();
      const bool outside = p.z() < 0 || (p.z() < 0.333 && p.head<2>().norm() < 0.1);
      const auto q = panda.inverse(target, panda.home());
      QCOMPARE(q.ok(), !outside);
      refused += outside ? 1 : 0;
    }
    QVERIFY(refused > 0);
  }

  void ik_reaches_top_down_grasps_on_the_table() {
    const ArmModel panda = ArmModel::panda();
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.5, 0.3, 0.1), Eigen::Vector3d(0.4, -0.3, 0.03),
                                    Eigen::Vector3d(0.3, 0.0, 0.4), Eigen::Vector3d(0.6, 0.0, 0.05)}) {
      const auto q = panda.inverse(toolPose(p, Eigen::Matrix3d::Identity()), panda.home());
      QVERIFY2(q.ok(), q.error().c_str());
      QVERIFY((panda.forward(*q).translation() - p).norm() < 1e-4);
    }
  }

  void unreachable_targets_are_refused_in_words_data() {
    QTest::addColumn<double>("x");
    QTest::addColumn<double>("y");
    QTest::addColumn<double>("z");
    QTest::addColumn<QString>("words");
    QTest::newRow("1.5 m away") << 1.5 << 0.0 << 0.333 << "m from the shoulder, beyond the arm's reach of";
    QTest::newRow("below the table") << 0.05 << 0.0 << -0.1 << "below the surface the arm stands on";
    QTest::newRow("inside the base") << 0.03 << -0.02 << 0.15 << "inside the arm's base";
    QTest::newRow("too high pointing down") << 0.0 << 0.0 << 1.15 << "no joint solution within the limits";
  }

  void unreachable_targets_are_refused_in_words() {
    QFETCH(double, x);
    QFETCH(double, y);
    QFETCH(double, z);
    QFETCH(QString, words);
    const ArmModel panda = ArmModel::panda();
    const auto q = panda.inverse(toolPose({x, y, z}, Eigen::Matrix3d::Identity()), panda.home());
    QVERIFY(!q.ok());
    QVERIFY2(q.error().find(words.toStdString()) != std::string::npos, q.error().c_str());
  }

  void the_reach_is_found_and_bounded_by_the_link_lengths() {
    const ArmModel panda = ArmModel::panda();
    QVERIFY((panda.shoulder() - Eigen::Vector3d(0, 0, 0.333)).norm() < 1e-12);
    // No pose gets farther than the reach; the links laid end to end would get 1.09 m.
    std::mt19937 rng(5);
    for (int i = 0; i < 2000; ++i)
      QVERIFY((panda.forward(randomJoints(panda, rng)).translation() - panda.shoulder()).norm() <=
              panda.reach() + 1e-9);
    QVERIFY(panda.reach() > 0.85 && panda.reach() < 1.09);
    qInfo("Panda reach from the shoulder to the fingertip centre: %.4f m", panda.reach());
  }

  // A fuzzed Panda variant (joint 6 five metres out, joint 5 on link 2): its reach lies along a
  // narrow ridge the coordinate ascent zig-zags up; with the sweeps bounded a step size it is still
  // found to within a micrometre of the unbounded search's 15.474825902 m, and no pose beats it.
  void a_long_arm_reach_along_a_ridge_is_still_found() {
    std::ifstream in(std::string(GW_SOURCE_DIR) + "/fuzz/regressions/urdf/long_arm_reach_ridge.urdf",
                     std::ios::binary);
    std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    QVERIFY(bytes.size() > 4000);
    const std::string path = kTmp + "/long_arm.urdf";
    std::ofstream(path, std::ios::binary) << bytes.substr(1);  // byte 0 is the harness's chain pick
    const auto arm = ArmModel::fromUrdf(path, "panda_link0", "panda_hand_tcp");
    QVERIFY2(arm.ok(), arm.error().c_str());
    QVERIFY2(std::abs(arm->reach() - 15.474825902) < 1e-6, std::to_string(arm->reach()).c_str());
    std::mt19937 rng(9);
    for (int i = 0; i < 2000; ++i)
      QVERIFY((arm->forward(randomJoints(*arm, rng)).translation() - arm->shoulder()).norm() <=
              arm->reach() + 1e-9);
  }

  void the_urdf_model_matches_the_dh_model() {
    const ArmModel panda = ArmModel::panda();
    auto urdf = ArmModel::fromUrdf(kPandaUrdf, "panda_link0", "panda_hand_tcp");
    QVERIFY2(urdf.ok(), urdf.error().c_str());
    QCOMPARE(urdf->name(), std::string("panda"));
    QCOMPARE(urdf->joints(), 7);
    QCOMPARE(urdf->jointNames(), panda.jointNames());
    QVERIFY(urdf->lowerLimits().isApprox(panda.lowerLimits()));
    QVERIFY(urdf->upperLimits().isApprox(panda.upperLimits()));
    QVERIFY(urdf->maxVelocities().isApprox(panda.maxVelocities()));
    QCOMPARE(urdf->linkNames().size(), panda.linkNames().size());
    std::mt19937 rng(3);
    for (int trial = 0; trial < 100; ++trial) {
      const Eigen::VectorXd q = randomJoints(panda, rng);
      QVERIFY(maxDifference(urdf->forward(q), panda.forward(q).matrix()) < 1e-6);
      const auto a = urdf->linkFrames(q), b = panda.linkFrames(q);
      for (std::size_t k = 0; k < a.size(); ++k)
        QVERIFY(maxDifference(a[k], b[k].matrix()) < 1e-6);
    }
    QVERIFY(std::fabs(urdf->reach() - panda.reach()) < 1e-3);
    Eigen::VectorXd home = panda.home();
    QVERIFY(urdf->setHome(home).ok());
    const auto q = urdf->inverse(toolPose({0.5, 0.3, 0.1}, Eigen::Matrix3d::Identity()), home);
    QVERIFY2(q.ok(), q.error().c_str());
  }

  void urdf_problems_name_the_file_data() {
    QTest::addColumn<QString>("file");  // "missing", "malformed" or the panda file
    QTest::addColumn<QString>("base");
    QTest::addColumn<QString>("tip");
    QTest::addColumn<QString>("words");
    QTest::newRow("missing file") << "missing" << "panda_link0" << "panda_hand_tcp" << "no such file";
    QTest::newRow("malformed xml") << "malformed" << "panda_link0" << "panda_hand_tcp"
                                   << "not a URDF robot description";
    QTest::newRow("unknown base link") << "panda" << "world" << "panda_hand_tcp"
                                       << "has no link named 'world'";
    QTest::newRow("unknown tip link") << "panda" << "panda_link0" << "gripper"
                                      << "has no link named 'gripper'";
    QTest::newRow("tip above base") << "panda" << "panda_hand_tcp" << "panda_link0"
                                    << "no chain runs from 'panda_hand_tcp' down to 'panda_link0'";
    QTest::newRow("no movable joint") << "panda" << "panda_link8" << "panda_hand_tcp"
                                      << "has 0 movable joints";
  }

  void urdf_problems_name_the_file() {
    QFETCH(QString, file);
    QFETCH(QString, base);
    QFETCH(QString, tip);
    QFETCH(QString, words);
    std::string path = kPandaUrdf;
    if (file == "missing") path = kTmp + "/no_such_robot.urdf";
    if (file == "malformed")
      path = writeTmp("malformed.urdf", "<robot name=\"x\"><link name=\"a\"><visual></robot");
    QVERIFY(!path.empty());
    const auto m = ArmModel::fromUrdf(path, base.toStdString(), tip.toStdString());
    QVERIFY(!m.ok());
    QVERIFY2(m.error().find(path) != std::string::npos, m.error().c_str());
    QVERIFY2(m.error().find(words.toStdString()) != std::string::npos, m.error().c_str());
  }

  void continuous_joints_have_no_limits() {
    const std::string path = writeTmp("turntable.urdf", R"(<robot name="turntable">
      <link name="base"/><link name="plate"/><link name="tip"/>
      <joint name="spin" type="continuous"><parent link="base"/><child link="plate"/>
        <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/></joint>
      <joint name="arm" type="fixed"><parent link="plate"/><child link="tip"/>
        <origin xyz="0.3 0 0"/></joint></robot>)");
    const auto m = ArmModel::fromUrdf(path, "base", "tip");
    QVERIFY2(m.ok(), m.error().c_str());
    QCOMPARE(m->joints(), 1);
    QVERIFY(std::isinf(m->lowerLimits()[0]) && m->lowerLimits()[0] < 0);
    QVERIFY(std::isinf(m->upperLimits()[0]) && m->upperLimits()[0] > 0);
    Eigen::VectorXd q(1);
    q << 7.0;  // more than a turn is still within an endless joint's limits
    QVERIFY(m->withinLimits(q));
    QVERIFY((m->forward(q).translation() -
             Eigen::Vector3d(0.3 * std::cos(7.0), 0.3 * std::sin(7.0), 0.1)).norm() < 1e-12);
  }

  void the_verifier_reports_a_target_beyond_reach_as_unreachable() {
    auto scene = plan::sceneFromJson(nlohmann::json::parse(R"({"objects": [
        {"name": "cube", "marker_base": [0.5, 0.3, 0.05],
         "extent_base": {"min": [0.475, 0.275, 0.0], "max": [0.525, 0.325, 0.06]}}],
        "table_plane_base": [0, 0, 1, 0]})"),
                                     "", false);
    QVERIFY2(scene.ok(), scene.error().c_str());
    auto plan = plan::planFromJson(nlohmann::json::parse(R"json({"task_steps": [
        {"step_id": 1, "action": "move_to([0.5, 0.3, 0.2])"},
        {"step_id": 2, "action": "move_to([0.9, 0.75, 0.3])"},
        {"step_id": 3, "action": "move_to([0.5, 0.3, 0.2])"},
        {"step_id": 4, "action": "rotate(90)"}]})json"));
    QVERIFY2(plan.ok(), plan.error().c_str());
    plan::VerifierSettings settings;
    settings.reachable = reachabilityCheck(std::make_shared<const ArmModel>(ArmModel::panda()));
    const plan::Verification v = plan::verifyPlan(*plan, *scene, "", settings);
    int unreachable = 0;
    for (const auto& f : v.findings) {
      if (f.kind != "unreachable") continue;
      ++unreachable;
      QCOMPARE(f.stepId, std::string("2"));
      QCOMPARE(f.type, plan::FindingType::Constraint);
      QVERIFY2(f.message.find("beyond the arm's reach") != std::string::npos, f.message.c_str());
    }
    QCOMPARE(unreachable, 1);
    QVERIFY(!v.steps[1].executable);
    QVERIFY(v.steps[0].executable && v.steps[2].executable && v.steps[3].executable);
  }
};

GW_TEST_GUILESS_MAIN(KinematicsTest)

}  // namespace kinematics_test

#include "kinematics_test.moc"
