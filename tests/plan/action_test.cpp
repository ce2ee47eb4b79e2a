// The plan language parser: every accepted form, every error kind with its column, bounds on
// hostile input, and reading plans in the VLM format with its spelling variants.
#include "plan/plan.h"
#include "support/test_main.h"

#include <QtTest>

namespace action_test {

using namespace gw::plan;


class ActionTest : public QObject {
  Q_OBJECT

 private slots:
  void accepted_forms_parse_to_the_same_action_data() {
    QTest::addColumn<std::string>("text");
    QTest::addColumn<std::string>("canonical");
    auto row = [](const char* name, const char* text, const char* canonical) {
      QTest::newRow(name) << std::string(text) << std::string(canonical);
    };
    row("move_to list", "move_to([0.4, 0.2, 0.3])", "move_to([0.4, 0.2, 0.3])");
    row("moveTo three numbers", "moveTo(0.4, 0.2, 0.3)", "move_to([0.4, 0.2, 0.3])");
    row("centimetres", "move_to([40 cm, 20cm, 300 mm])", "move_to([0.4, 0.2, 0.3])");
    row("named axes", "move_to(z=0.3, y=0.2, x=0.4)", "move_to([0.4, 0.2, 0.3])");
    row("named position", "move_to(position=[0.4, 0.2, 0.3], speed=0.1)",
        "move_to([0.4, 0.2, 0.3], speed=0.1)");
    row("tuple and trailing comma", "move_to((0.4, 0.2, 0.3),)", "move_to([0.4, 0.2, 0.3])");
    row("object target", "move_to('mug')", "move_to('mug')");
    row("grasp object", "grasp('mug')", "grasp('mug')");
    row("grasp typographic quotes", "grasp(\xE2\x80\x98mug\xE2\x80\x99)", "grasp('mug')");
    row("grasp force only", "grasp(4)", "grasp(force=4)");
    row("grasp newtons", "grasp(4 N)", "grasp(force=4)");
    row("grasp both", "grasp(\"mug\", 4.5)", "grasp('mug', force=4.5)");
    row("grasp named", "grasp(force=3, object=mug, approach='top')",
        "grasp('mug', force=3, approach='top')");
    row("grasp colon", "grasp(force: 3)", "grasp(force=3)");
    row("release", "release()", "release()");
    row("release object", "release('mug');", "release('mug')");
    row("comment", "release()  # open the gripper", "release()");
    row("rotate yaw", "rotate(90)", "rotate([0, 0, 1], 90)");
    row("rotate axis name", "rotate('x', -45 deg)", "rotate([1, 0, 0], -45)");
    row("rotate axis vector", "rotate([0, 0, 2], 30)", "rotate([0, 0, 1], 30)");
    row("rotate radians", "rotate(yaw, 1.5707963 rad)", "rotate([0, 0, 1], 90)");
    row("rotate rpy", "rotate(10, 20, 30)", "rotate(10, 20, 30)");
    row("rotate rpy list", "rotate([10, 20, 30])", "rotate(10, 20, 30)");
    row("rotate named rpy", "rotate(pitch=20)", "rotate(0, 20, 0)");
    row("rotate degree sign", "rotate(z, 45\xC2\xB0)", "rotate([0, 0, 1], 45)");
    row("case and underscores", "Move_To([0.4, 0.2, 0.3])", "move_to([0.4, 0.2, 0.3])");
    row("speed unit", "move_to([0.4, 0.2, 0.3], speed=50 mm/s)", "move_to([0.4, 0.2, 0.3], speed=0.05)");
    row("exponent", "move_to([4e-1, 2E-1, 0.3])", "move_to([0.4, 0.2, 0.3])");
    // Found by fuzzing: the axis was normalised again after the round trip through the text.
    row("axis normalised once", "rotatE(axis=[0, 8, 2],angle= 3)", "rotate([0, 0.970143, 0.242536], 3)");
  }

  void accepted_forms_parse_to_the_same_action() {
    QFETCH(std::string, text);
    QFETCH(std::string, canonical);
    const ActionParse p = parseAction(text);
    QVERIFY2(p.ok(), p.error ? p.error->message.c_str() : "");
    QCOMPARE(formatAction(*p.action), canonical);
    const ActionParse again = parseAction(canonical);  // the canonical text reads back the same
    QVERIFY(again.ok());
    QCOMPARE(formatAction(*again.action), canonical);
  }

  void errors_name_their_kind_and_column_data() {
    QTest::addColumn<std::string>("text");
    QTest::addColumn<QString>("kind");
    QTest::addColumn<int>("column");
    QTest::addColumn<QString>("mentions");
    auto row = [](const char* name, const char* text, const char* kind, int column,
                  const char* mentions) {
      QTest::newRow(name) << std::string(text) << QString(kind) << column << QString(mentions);
    };
    row("unknown function", "liftTo(0.3)", "unknown_function", 1, "liftTo");
    row("unknown after spaces", "  pour('water')", "unknown_function", 3, "pour");
    row("prose", "lift the mug", "syntax", 6, "expected '('");
    row("empty", "   ", "syntax", 4, "empty");
    row("unclosed call", "move_to([0.4, 0.2, 0.3]", "syntax", 24, "expected ',' or ')'");
    row("unclosed string", "grasp('mug)", "syntax", 7, "not closed");
    row("two calls", "move_to([0.4, 0.2, 0.3]) grasp(4)", "syntax", 26, "one action per step");
    row("bad value", "grasp(@)", "syntax", 7, "expected a value");
    row("nesting", "move_to([[[[[1]]]]])", "syntax", 13, "nested");
    row("two coordinates", "move_to(0.4, 0.2)", "argument_count", 1, "found 2");
    row("list of two", "move_to([0.4, 0.2])", "argument_count", 9, "list of 3");
    row("single number", "move_to(0.4)", "argument_count", 1, "position");
    row("release argument", "release(5)", "argument_type", 9, "number");
    row("two forces", "grasp(3, 4)", "argument_count", 1, "one force");
    row("force as length", "grasp(4 cm)", "argument_type", 7, "a force");
    row("force as string", "grasp('mug', force='strong')", "argument_type", 20, "number");
    row("coordinate name", "move_to([x, y, z])", "argument_type", 10, "name 'x'");
    row("unknown parameter", "grasp('mug', grip=5)", "unknown_parameter", 14, "grip");
    row("duplicate parameter", "grasp(force=1, force=2)", "unknown_parameter", 16, "twice");
    row("target twice", "move_to([0.4, 0.2, 0.3], x=0.1)", "argument_count", 1, "twice");
    row("bad axis", "rotate('w', 10)", "argument_type", 8, "unknown axis");
    row("zero axis", "rotate([0, 0, 0], 10)", "argument_type", 8, "zero");
    row("rotation twice", "rotate(10, yaw=20)", "argument_count", 1, "twice");
    row("rotate nothing", "rotate()", "argument_count", 1, "rotate takes");
  }

  void errors_name_their_kind_and_column() {
    QFETCH(std::string, text);
    QFETCH(QString, kind);
    QFETCH(int, column);
    QFETCH(QString, mentions);
    const ActionParse p = parseAction(text);
    QVERIFY(!p.ok());
    QCOMPARE(QString::fromStdString(p.error->kind), kind);
    QCOMPARE(p.error->column, column);
    QVERIFY2(QString::fromStdString(p.error->message).contains(mentions),
             p.error->message.c_str());
  }

  void oversized_and_hostile_text_is_refused_not_crashed() {
    QVERIFY(!parseAction(std::string(kMaxActionChars + 1, 'a')).ok());
    QVERIFY(!parseAction("move_to(" + std::string(1000, '[')).ok());
    QVERIFY(!parseAction(std::string("grasp(1e999)")).ok());
    std::string many = "grasp(";
    for (int i = 0; i < 40; ++i) many += "1,";
    QVERIFY(!parseAction(many + "1)").ok());
    QVERIFY(!parseAction(std::string("grasp(\0)", 8)).ok());
    QVERIFY(!parseAction("\xE2\x80").ok());
  }

  void plans_read_the_vlm_format_and_its_variants() {
    const auto j = nlohmann::json::parse(R"js({
      "scene_description": {"objects": [{"name": "mug", "position": [0.2, 0.6, 0.1]}]},
      "steps": [{"id": "a", "command": "move_to([0.2, 0.6, 0.1])", "description": "reach"},
                "grasp('mug', 4)",
                {"step_id": 3, "action": {"function": "release"}},
                {"step_id": 3, "action": "release()"}],
      "issues": ["none"], "flag": "complete", "ROI": {"x": 100, "y": 50, "w": 20, "h": 10}})js");
    auto plan = planFromJson(j);
    QVERIFY2(plan.ok(), plan.error().c_str());
    QCOMPARE(plan->steps.size(), std::size_t(4));
    QCOMPARE(plan->steps[0].id, std::string("a"));
    QCOMPARE(plan->steps[0].description, std::string("reach"));
    QCOMPARE(plan->steps[1].id, std::string("2"));
    QVERIFY(plan->steps[1].parse.ok());
    QVERIFY(!plan->steps[2].parse.ok());  // an action that is not a string
    QCOMPARE(plan->steps[3].id, std::string("3#4"));  // a repeated id is made unique
    QVERIFY(plan->flagComplete && *plan->flagComplete);
    QVERIFY(plan->roi);
    QCOMPARE(plan->roi->x(), 110.0);
    QCOMPARE(plan->roi->y(), 55.0);
    QVERIFY(!plan->notes.empty());
    QCOMPARE(planToJson(*plan)["task_steps"].size(), std::size_t(4));
  }

  void flags_and_regions_of_interest_accept_their_spellings_data() {
    QTest::addColumn<std::string>("json");
    QTest::addColumn<int>("flag");  // -1: none
    QTest::addColumn<double>("u");   // -1: no ROI
    QTest::newRow("one") << std::string(R"({"task_steps": [], "flag": 1, "roi": [10, 20]})") << 1 << 10.0;
    QTest::newRow("zero") << std::string(R"({"task_steps": [], "flag": 0})") << 0 << -1.0;
    QTest::newRow("bool") << std::string(R"({"task_steps": [], "flag": true})") << 1 << -1.0;
    QTest::newRow("text") << std::string(R"({"task_steps": [], "flag": "incomplete"})") << 0 << -1.0;
    QTest::newRow("bad flag") << std::string(R"({"task_steps": [], "flag": "maybe"})") << -1 << -1.0;
    QTest::newRow("box") << std::string(R"({"task_steps": [], "roi": [10, 20, 30, 40]})") << -1 << 20.0;
    QTest::newRow("centre") << std::string(R"({"task_steps": [], "region_of_interest": {"center": [7, 8]}})")
                            << -1 << 7.0;
    QTest::newRow("u v") << std::string(R"({"task_steps": [], "roi": {"u": 3, "v": 4}})") << -1 << 3.0;
    QTest::newRow("garbage roi") << std::string(R"({"task_steps": [], "roi": "top left"})") << -1 << -1.0;
  }

  void flags_and_regions_of_interest_accept_their_spellings() {
    QFETCH(std::string, json);
    QFETCH(int, flag);
    QFETCH(double, u);
    auto plan = planFromJson(nlohmann::json::parse(json));
    QVERIFY(plan.ok());
    QCOMPARE(plan->flagComplete.has_value() ? int(*plan->flagComplete) : -1, flag);
    QCOMPARE(plan->roi.has_value() ? plan->roi->x() : -1.0, u);
  }

  void plans_without_a_step_list_are_errors() {
    QVERIFY(!planFromJson(nlohmann::json::parse("[]")).ok());
    QVERIFY(!planFromJson(nlohmann::json::parse(R"({"scene_description": {}})")).ok());
    QVERIFY(!planFromJson(nlohmann::json::parse(R"({"task_steps": "move"})")).ok());
    QVERIFY(!planFromJson(nlohmann::json::parse(R"({"task_steps": [42]})")).ok());
    nlohmann::json big = {{"task_steps", nlohmann::json::array()}};
    for (std::size_t i = 0; i <= kMaxPlanSteps; ++i) big["task_steps"].push_back("release()");
    QVERIFY(!planFromJson(big).ok());
  }
};

GW_TEST_APPLESS_MAIN(ActionTest)

}  // namespace action_test

#include "action_test.moc"
