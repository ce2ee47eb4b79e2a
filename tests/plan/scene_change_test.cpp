// plan::compareScenes: a newer view of the cell against the approved scene, for the steps still to
// run. A moved target matters to the steps about it; a bystander that moved far from every path
// does not, one that moved into a path does; an object the approved scene lacked, lying in a
// remaining motion, is a new obstacle; a carried object is expected where the steps done put it;
// moves under the tolerance are no change; cloud points where the approved cloud had none, near a
// remaining motion, make an obstacle, the arm's own do not.
#include "plan/scene_change.h"
#include "support/test_main.h"

#include <QtTest>

#include <algorithm>

namespace scene_change_test {

using namespace gw;

namespace {

plan::SceneObject object(const std::string& name, const Eigen::Vector3d& centre, const Eigen::Vector3d& size) {
  plan::SceneObject o;
  o.name = name;
  o.marker = centre + Eigen::Vector3d(0, 0, size.z() / 2);  // on its top
  o.extent = plan::Box{centre - size / 2, centre + size / 2};
  return o;
}

// A mug at (0.5, 0, 0.05) carried to (0.5, 0.3, 0.05); a bowl far off at (0.2, -0.5, 0.04).
plan::Scene cell() {
  plan::Scene s;
  s.objects.push_back(object("mug", {0.5, 0.0, 0.05}, {0.08, 0.08, 0.1}));
  s.objects.push_back(object("bowl", {0.2, -0.5, 0.04}, {0.15, 0.15, 0.08}));
  return s;
}

plan::Plan pickAndPlace() {
  auto p = plan::planFromJson(nlohmann::json::parse(R"json({"task_steps": [
    {"step_id": 1, "action": "move_to([0.5, 0.0, 0.25])"},
    {"step_id": 2, "action": "move_to([0.5, 0.0, 0.08])"},
    {"step_id": 3, "action": "grasp(5)"},
    {"step_id": 4, "action": "move_to([0.5, 0.0, 0.25])"},
    {"step_id": 5, "action": "move_to([0.5, 0.3, 0.25])"},
    {"step_id": 6, "action": "move_to([0.5, 0.3, 0.08])"},
    {"step_id": 7, "action": "release()"}]})json"));
  return *p;
}

plan::Scene moved(plan::Scene s, const std::string& name, const Eigen::Vector3d& by) {
  for (auto& o : s.objects)
    if (o.name == name) {
      o.marker += by;
      o.extent = o.extent->shifted(by);
    }
  return s;
}

bool has(const std::vector<std::string>& ids, const std::string& id) { return std::find(ids.begin(), ids.end(), id) != ids.end(); }

std::shared_ptr<const plan::ObstacleCloud> cloudOf(std::vector<Eigen::Vector3f> points) {
  return plan::ObstacleCloud::fromPoints(points);
}

// A 1 cm grid of table points (z = 0) over [0, 1] x [-1, 1].
std::vector<Eigen::Vector3f> table() {
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i <= 100; ++i)
    for (int j = -100; j <= 100; ++j) points.emplace_back(i * 0.01f, j * 0.01f, 0.0f);
  return points;
}

}  // namespace

class SceneChangeTest : public QObject {
  Q_OBJECT

 private slots:
  void a_moved_target_affects_the_steps_about_it() {
    const plan::SceneChange c = plan::compareScenes(cell(), moved(cell(), "mug", {0.05, 0, 0}), pickAndPlace(), 1);
    QVERIFY(c.matters());
    QCOMPARE(c.moved.size(), size_t(1));
    QCOMPARE(c.moved[0].name, std::string("mug"));
    QVERIFY(std::abs(c.moved[0].byM - 0.05) < 1e-9);
    QVERIFY(c.moved[0].affects);
    // The descent to it, the grasp and the carry are about the mug; step 1 is done.
    for (const char* id : {"2", "3", "4", "5", "6", "7"}) QVERIFY2(has(c.affectedSteps, id), id);
    QVERIFY(!has(c.affectedSteps, "1"));
    QCOMPARE(c.newObstacles, 0);
  }

  void a_bystander_moved_far_from_every_path_is_only_noted() {
    const plan::SceneChange c = plan::compareScenes(cell(), moved(cell(), "bowl", {0.0, -0.1, 0}), pickAndPlace(), 1);
    QVERIFY(!c.matters());
    QCOMPARE(c.moved.size(), size_t(1));
    QCOMPARE(c.moved[0].name, std::string("bowl"));
    QVERIFY(!c.moved[0].affects);
    QVERIFY(c.affectedSteps.empty());
    QVERIFY(!c.notes.empty());
  }

  void a_bystander_moved_into_a_path_is_an_obstacle() {
    // The bowl put down under the carry from (0.5, 0, 0.25) to (0.5, 0.3, 0.25), its top at 0.23.
    plan::Scene now = moved(cell(), "bowl", Eigen::Vector3d(0.5, 0.15, 0.19) - Eigen::Vector3d(0.2, -0.5, 0.04));
    const plan::SceneChange c = plan::compareScenes(cell(), now, pickAndPlace(), 1);
    QVERIFY(c.matters());
    QCOMPARE(c.newObstacles, 1);
    QVERIFY(has(c.affectedSteps, "5"));
  }

  void a_new_object_in_a_remaining_motion_is_an_obstacle_and_one_elsewhere_is_not() {
    plan::Scene now = cell();
    now.objects.push_back(object("box", {0.5, 0.15, 0.2}, {0.1, 0.1, 0.1}));  // across the carry
    plan::SceneChange c = plan::compareScenes(cell(), now, pickAndPlace(), 1);
    QCOMPARE(c.newObstacles, 1);
    QVERIFY(has(c.affectedSteps, "5"));
    QVERIFY(!has(c.affectedSteps, "2"));
    now.objects.back() = object("box", {0.9, -0.8, 0.05}, {0.1, 0.1, 0.1});  // far off
    c = plan::compareScenes(cell(), now, pickAndPlace(), 1);
    QVERIFY(!c.matters());
  }

  void a_carried_object_is_expected_where_the_steps_done_put_it() {
    // After step 5 the mug hangs 0.3 m to the left of where it stood: there, nothing moved.
    plan::SceneChange c = plan::compareScenes(cell(), moved(cell(), "mug", {0, 0.3, 0.17}), pickAndPlace(), 5);
    QVERIFY2(!c.matters(), c.notes.empty() ? "" : c.notes.front().c_str());
    QVERIFY(c.moved.empty());
    // Where it stood it would have slipped out of the gripper: that matters to the rest.
    c = plan::compareScenes(cell(), cell(), pickAndPlace(), 5);
    QVERIFY(c.matters());
    QVERIFY(has(c.affectedSteps, "6") && has(c.affectedSteps, "7"));
  }

  void moves_under_the_tolerance_are_no_change() {
    const plan::SceneChange c = plan::compareScenes(cell(), moved(cell(), "mug", {0.012, 0.01, 0}), pickAndPlace(), 1);
    QVERIFY(!c.matters());
    QVERIFY(c.moved.empty());
    plan::SceneChangeParams tight;
    tight.moveToleranceM = 0.01;
    QVERIFY(plan::compareScenes(cell(), moved(cell(), "mug", {0.012, 0.01, 0}), pickAndPlace(), 1, tight).matters());
  }

  void a_vanished_target_matters() {
    plan::Scene now = cell();
    now.objects.erase(now.objects.begin());
    const plan::SceneChange c = plan::compareScenes(cell(), now, pickAndPlace(), 1);
    QVERIFY(c.matters());
    QCOMPARE(c.gone, std::vector<std::string>{"mug"});
  }

  void new_cloud_points_near_a_motion_are_an_obstacle_but_the_arms_are_not() {
    plan::Scene approved = cell(), now = cell();
    now.objects[0] = moved(cell(), "mug", {0, 0, 0.17}).objects[0];  // held up at the effector after step 4
    approved.cloud = cloudOf(table());
    std::vector<Eigen::Vector3f> withHand = table();
    for (int i = 0; i < 8; ++i)  // a hand at 0.24 m over (0.5, 0.2), across the carry
      for (int j = 0; j < 8; ++j) withHand.emplace_back(0.47f + i * 0.01f, 0.17f + j * 0.01f, 0.24f);
    now.cloud = cloudOf(withHand);
    plan::SceneChange c = plan::compareScenes(approved, now, pickAndPlace(), 4);
    QCOMPARE(c.newObstacles, 1);
    QVERIFY(has(c.affectedSteps, "5"));
    // The same points around the effector where the rest begins (at (0.5, 0, 0.25) after step 4)
    // are the arm and what it holds.
    std::vector<Eigen::Vector3f> withArm = table();
    for (int i = 0; i < 8; ++i)
      for (int j = 0; j < 8; ++j) withArm.emplace_back(0.47f + i * 0.01f, -0.03f + j * 0.01f, 0.3f);
    now.cloud = cloudOf(withArm);
    c = plan::compareScenes(approved, now, pickAndPlace(), 4);
    QVERIFY2(!c.matters(), c.notes.empty() ? "" : c.notes.front().c_str());
  }

  void objects_match_by_name_first_then_by_place() {
    // The new view names its objects otherwise (a segmenter numbering them): matched by place.
    plan::Scene now = moved(cell(), "bowl", {0.0, -0.1, 0});
    now.objects[0].name = "object_2";
    now.objects[1].name = "object_1";
    const plan::SceneChange c = plan::compareScenes(cell(), now, pickAndPlace(), 1);
    QVERIFY(c.gone.empty());
    QCOMPARE(c.moved.size(), size_t(1));
    QCOMPARE(c.moved[0].name, std::string("bowl"));
    QVERIFY(!c.matters());
  }
};

GW_TEST_APPLESS_MAIN(SceneChangeTest)

}  // namespace scene_change_test

#include "scene_change_test.moc"
