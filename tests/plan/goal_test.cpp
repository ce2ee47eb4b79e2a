// Goal predicates read from task text, and their evaluation on simulated world states.
#include "plan/goal.h"
#include "plan/simulation.h"
#include "support/test_main.h"

#include <QtTest>

namespace goal_test {

using namespace gw::plan;

namespace {

Scene tabletop() {
  auto scene = sceneFromJson(nlohmann::json::parse(R"({"objects": [
      {"name": "headphones", "marker_base": [0.45, 0.20, 0.07], "fragile": true,
       "extent_base": {"min": [0.40, 0.15, 0.0], "max": [0.50, 0.25, 0.08]}},
      {"name": "stand", "marker_base": [0.70, 0.50, 0.26],
       "extent_base": {"min": [0.68, 0.48, 0.0], "max": [0.72, 0.52, 0.28]}},
      {"name": "coffee mug", "marker_base": [0.24, 0.64, 0.09],
       "extent_base": {"min": [0.20, 0.60, 0.0], "max": [0.28, 0.68, 0.10]}},
      {"name": "plate", "marker_base": [0.68, 0.10, 0.015],
       "extent_base": {"min": [0.60, 0.02, 0.0], "max": [0.76, 0.18, 0.02]}},
      {"name": "box", "marker_base": [0.1, 0.1, 0.05]}]})"),
                             "", false);
  return scene.value();
}

const char* kindName(GoalKind k) {
  switch (k) {
    case GoalKind::On: return "on";
    case GoalKind::In: return "in";
    case GoalKind::Hang: return "hang";
    case GoalKind::Held: return "held";
    case GoalKind::At: return "at";
    case GoalKind::Near: return "near";
  }
  return "?";
}

// "hang headphones stand; held coffee mug"
QString summary(const Goal& g, const Scene& s) {
  QStringList parts;
  for (const auto& c : g.clauses) {
    QString p = kindName(c.kind);
    p += " " + QString::fromStdString(s.objects[std::size_t(c.object)].name);
    if (c.support >= 0) p += " " + QString::fromStdString(s.objects[std::size_t(c.support)].name);
    if (c.kind == GoalKind::At)
      p += QString(" %1,%2,%3").arg(c.point.x()).arg(c.point.y()).arg(c.point.z());
    parts << p;
  }
  return parts.join("; ");
}

}  // namespace

class GoalTest : public QObject {
  Q_OBJECT

 private slots:
  void tasks_read_as_goal_predicates_data() {
    QTest::addColumn<QString>("task");
    QTest::addColumn<QString>("goal");  // empty: not understood
    QTest::newRow("hang") << "Hang the headphones on the stand." << "hang headphones stand";
    QTest::newRow("put on") << "put the coffee mug on the plate" << "on coffee mug plate";
    QTest::newRow("on top of") << "Place the plate on top of the box" << "on plate box";
    QTest::newRow("into") << "drop the headphone into the box" << "in headphones box";
    QTest::newRow("pick") << "pick up the coffee mug" << "held coffee mug";
    QTest::newRow("pick then place")
        << "Pick up the plate and then put it onto the stand" << "on plate stand";
    QTest::newRow("two objects")
        << "move the box next to the plate, then hang the headphones on the stand"
        << "near box plate; hang headphones stand";
    QTest::newRow("position") << "move the plate to [0.5, 0.4, 0.1]" << "at plate 0.5,0.4,0.1";
    QTest::newRow("position in parentheses")
        << "place the box at (0.3, 0.3, 0.05) carefully" << "at box 0.3,0.3,0.05";
    QTest::newRow("relative: to the left")
        << "pick up the coffee mug and place it 20 cm to the left" << "at coffee mug 0.24,0.84,0.09";
    QTest::newRow("relative: forward in metres") << "move the plate 0.1 m forward" << "at plate 0.78,0.1,0.015";
    QTest::newRow("relative: left of another object")
        << "put the box 10 cm to the left of the plate" << "at box 0.68,0.2,0.05";
    QTest::newRow("next to") << "put the plate next to the coffee mug" << "near plate coffee mug";
    QTest::newRow("put headphones on a stand is hanging") << "put the headphones on the stand" << "hang headphones stand";
    QTest::newRow("the stand's hook") << "place the headphone onto the stand's hook" << "hang headphones stand";
    QTest::newRow("take off, then place")
        << "take the headphones off the stand and place them at [0.3, 0.4, 0.16]" << "at headphones 0.3,0.4,0.16";
    QTest::newRow("remove from")
        << "remove the headphone from the stand, then put it at [0.3, 0.4, 0.16]" << "at headphones 0.3,0.4,0.16";
    QTest::newRow("move the stand, then hang on it")
        << "move the stand to [0.5, 0.3, 0], then hang the headphones on it" << "at stand 0.5,0.3,0; hang headphones stand";
    QTest::newRow("music without a hand in the scene") << "I want to listen to music" << "";
    QTest::newRow("unknown object") << "put the banana on the plate" << "";
    QTest::newRow("no verb") << "the mug and the plate" << "";
    QTest::newRow("no destination") << "move the plate" << "";
    QTest::newRow("empty") << "" << "";
  }

  void tasks_read_as_goal_predicates() {
    QFETCH(QString, task);
    QFETCH(QString, goal);
    const Scene scene = tabletop();
    const Goal g = parseGoal(task.toStdString(), scene);
    QCOMPARE(g.understood, !goal.isEmpty());
    if (g.understood) QCOMPARE(summary(g, scene), goal);
    else QVERIFY(!g.reason.empty());
  }

  void abstract_instructions_read_as_the_headphone_on_the_hand() {
    auto scene = sceneFromJson(nlohmann::json::parse(R"({"objects": [
        {"name": "headphone", "marker_base": [0.45, 0.20, 0.07]},
        {"name": "hand", "marker_base": [0.40, 0.40, 0.03]}]})"), "", false).value();
    for (const char* task : {"I want to listen to music", "I'd like to listen to some music.", "hand me the headphones",
                             "please give me the headphone", "give the headphones to me"}) {
      const Goal g = parseGoal(task, scene);
      QVERIFY2(g.understood, (std::string(task) + ": " + g.reason).c_str());
      QCOMPARE(summary(g, scene), QString("on headphone hand"));
    }
    QVERIFY(!parseGoal("I am hungry", scene).understood);
  }

  void hanging_needs_the_grasp_point_within_tolerance_above_the_support() {
    const Scene scene = tabletop();
    const Goal g = parseGoal("hang the headphones on the stand", scene);
    for (double z : {0.29, 0.30, 0.345}) {
      WorldState w = WorldState::initial(scene, Eigen::Vector3d(0.45, 0.20, 0.07));
      w.grasp(0);
      w.moveEffector({0.70, 0.50, z});
      w.release();
      const GoalReport r = evaluateGoal(g, scene, w, 0.03);
      QVERIFY(r.known);
      QCOMPARE(r.reached, z <= 0.28 + 0.03);
      if (!r.reached) {
        QVERIFY(!r.hints.empty());
        QVERIFY2(r.hints[0].find("[0.70, 0.50, 0.29]") != std::string::npos, r.hints[0].c_str());
      }
    }
  }

  void a_held_object_or_one_never_moved_does_not_reach_a_placement_goal() {
    const Scene scene = tabletop();
    const Goal g = parseGoal("put the coffee mug on the plate", scene);
    WorldState w = WorldState::initial(scene, Eigen::Vector3d(0.24, 0.64, 0.09));
    GoalReport r = evaluateGoal(g, scene, w, 0.03);
    QVERIFY(!r.reached);
    QVERIFY(r.unmet[0].find("never moved") != std::string::npos);
    w.grasp(2);
    w.moveEffector({0.68, 0.10, 0.115});
    r = evaluateGoal(g, scene, w, 0.03);
    QVERIFY(!r.reached);
    QVERIFY(r.unmet[0].find("still held") != std::string::npos);
    w.release();
    r = evaluateGoal(g, scene, w, 0.03);
    QVERIFY2(r.reached, r.unmet.empty() ? "" : r.unmet[0].c_str());
  }

  void the_held_object_moves_with_the_effector_keeping_its_offset() {
    const Scene scene = tabletop();
    WorldState w = WorldState::initial(scene, Eigen::Vector3d(0.25, 0.64, 0.12));
    w.grasp(2);
    w.moveEffector({0.55, 0.34, 0.32});
    QVERIFY((w.objects[2].position - Eigen::Vector3d(0.54, 0.34, 0.29)).norm() < 1e-12);
    QVERIFY((w.objects[2].extent->min - Eigen::Vector3d(0.50, 0.30, 0.20)).norm() < 1e-12);
    w.release();
    QVERIFY(w.objects[2].graspPoint.has_value());
    w.moveEffector({0.1, 0.1, 0.5});
    QVERIFY((w.objects[2].position - Eigen::Vector3d(0.54, 0.34, 0.29)).norm() < 1e-12);
  }
};

GW_TEST_APPLESS_MAIN(GoalTest)

}  // namespace goal_test

#include "goal_test.moc"
