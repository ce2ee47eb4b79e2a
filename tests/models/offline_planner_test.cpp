// The offline planner: each task pattern becomes the expected steps for a real arm (approach
// above, go down, grasp, lift, ...), every answer satisfies the prompts/ schemas, unsafe or
// unknown requests become issues with flag 0, and it never presents itself as a model.
#include "models/json_schema.h"
#include "models/offline_planner.h"
#include "support/chat_fixtures.h"
#include "support/test_main.h"
#include "task/task_parser.h"

#include <QtTest/QtTest>

namespace offline_planner_test {

using nlohmann::json;

namespace {

// The context the prompt builder makes from tests/models/data/tabletop_scene.json.
json tabletopContext(const std::string& task) {
  return {{"kind", "vlm"},
          {"strategy", "direct"},
          {"task", task},
          {"objects",
           {{{"name", "mug"}, {"label", 1}, {"fragile", false}, {"position", {0.41, 0.12, 0.03}},
             {"extent_min", {0.37, 0.08, 0.0}}, {"extent_max", {0.45, 0.16, 0.10}}},
            {{"name", "plate"}, {"label", 2}, {"fragile", false}, {"position", {0.55, -0.15, 0.01}},
             {"extent_min", {0.45, -0.25, 0.0}}, {"extent_max", {0.65, -0.05, 0.02}}},
            {{"name", "wine_glass"}, {"label", 3}, {"fragile", true}, {"position", {0.60, 0.00, 0.08}}},
            {{"name", "hook"}, {"label", 4}, {"fragile", false}, {"position", {0.70, -0.30, 0.40}}}}},
          {"constraints",
           {{"max_grip_force_n", 10}, {"fragile_grip_force_n", 5}, {"min_obstacle_distance_m", 0.1},
            {"safe_zone", {{"min", {0, -1, 0}}, {"max", {1, 1, 1}}}}}}};
}

std::string actions(const json& plan) {
  std::string out;
  for (const auto& step : plan["task_steps"]) out += step["action"].get<std::string>() + "\n";
  return out;
}

}  // namespace

class OfflinePlannerTest : public QObject {
  Q_OBJECT

 private slots:
  void plans_each_task_pattern_data();
  void plans_each_task_pattern();
  void refuses_what_it_cannot_do_safely_data();
  void refuses_what_it_cannot_do_safely();
  void answers_satisfy_both_vlm_schemas();
  void answers_through_the_backend_interface_without_claiming_to_be_a_model();
  void refuses_to_supervise_and_needs_a_context();
  void reads_clauses_objects_and_numbers_from_task_text();
  void reads_hostile_task_text_in_time_linear_in_its_length();
  void plans_the_four_headphone_tasks_data();
  void plans_the_four_headphone_tasks();
};

namespace {

// A headphone standing on the table (band top at 0.16), a stand whose hook tops out at 0.33, a
// hand pad 3 cm high.
json headphoneContext(const std::string& task) {
  json c = tabletopContext(task);
  c["objects"] = {{{"name", "headphone"}, {"label", 1}, {"position", {0.40, 0.10, 0.06}},
                   {"extent_min", {0.35, 0.02, 0.0}}, {"extent_max", {0.45, 0.18, 0.16}}},
                  {{"name", "stand"}, {"label", 2}, {"position", {0.50, 0.30, 0.15}},
                   {"extent_min", {0.43, 0.23, 0.0}}, {"extent_max", {0.57, 0.37, 0.33}}},
                  {{"name", "hand"}, {"label", 3}, {"position", {0.35, 0.40, 0.03}},
                   {"extent_min", {0.30, 0.31, 0.0}}, {"extent_max", {0.40, 0.49, 0.03}}}};
  return c;
}

}  // namespace

void OfflinePlannerTest::plans_the_four_headphone_tasks_data() {
  QTest::addColumn<QString>("task");
  QTest::addColumn<QString>("expected");
  // The headphone is grasped at its bridge (1 cm under its top), released 1 cm over the hook; it is
  // carried with its bottom 3 cm over the highest object near the way (here the stand's 0.33 m).
  const QString pickHeadphone =
      "move_to([0.400, 0.100, 0.250])\nmove_to([0.400, 0.100, 0.150])\ngrasp('headphone')\nmove_to([0.400, 0.100, 0.250])\n";
  const QString onHook = "move_to([0.400, 0.100, 0.510])\nmove_to([0.500, 0.300, 0.510])\nmove_to([0.500, 0.300, 0.340])\n"
                         "release()\nmove_to([0.500, 0.300, 0.440])\n";
  QTest::newRow("1: hang") << "hang the headphone on the stand" << pickHeadphone + onHook;
  QTest::newRow("1: put on the stand's hook") << "put the headphones on the stand's hook" << pickHeadphone + onHook;
  QTest::newRow("2: take off, place at")
      << "take the headphone off the stand and place it at [0.3, 0.2, 0.16]"
      << pickHeadphone + "move_to([0.400, 0.100, 0.510])\nmove_to([0.300, 0.200, 0.510])\nmove_to([0.300, 0.200, 0.160])\nrelease()\nmove_to([0.300, 0.200, 0.260])\n";
  // The stand is carried by its hook; a point on the table is where its base goes.
  QTest::newRow("3: move the stand, then hang")
      << "move the stand to [0.6, 0.2, 0.0], then hang the headphone on it"
      << "move_to([0.500, 0.300, 0.420])\nmove_to([0.500, 0.300, 0.320])\ngrasp('stand')\nmove_to([0.500, 0.300, 0.420])\n"
         "move_to([0.500, 0.300, 0.510])\nmove_to([0.600, 0.200, 0.510])\nmove_to([0.600, 0.200, 0.330])\nrelease()\nmove_to([0.600, 0.200, 0.430])\n"
         "move_to([0.400, 0.100, 0.430])\n" +  // over level first, then down to the headphone
             pickHeadphone +
             "move_to([0.400, 0.100, 0.520])\nmove_to([0.600, 0.200, 0.520])\nmove_to([0.600, 0.200, 0.350])\nrelease()\n"
             "move_to([0.600, 0.200, 0.450])\n";
  // Its bottom 1 cm over the hand's top: the bridge at 0.03 + 0.15 + 0.01.
  const QString toHand = "move_to([0.400, 0.100, 0.510])\nmove_to([0.350, 0.400, 0.510])\nmove_to([0.350, 0.400, 0.190])\nrelease()\nmove_to([0.350, 0.400, 0.290])\n";
  QTest::newRow("4: listen to music") << "I want to listen to music" << pickHeadphone + toHand;
  QTest::newRow("4: hand me") << "hand me the headphones" << pickHeadphone + toHand;
  QTest::newRow("next to") << "put the headphone next to the hand"
                           << pickHeadphone + "move_to([0.400, 0.100, 0.510])\nmove_to([0.350, 0.600, 0.510])\nmove_to([0.350, 0.600, 0.160])\nrelease()\nmove_to([0.350, 0.600, 0.260])\n";
}

void OfflinePlannerTest::plans_the_four_headphone_tasks() {
  QFETCH(QString, task);
  QFETCH(QString, expected);
  auto plan = gw::models::planOffline(headphoneContext(task.toStdString()));
  QVERIFY2(plan.ok(), plan.error().c_str());
  QVERIFY2((*plan)["issues"].empty(), (*plan)["issues"].dump().c_str());
  QVERIFY2(QString::fromStdString(actions(*plan)) == expected, ("FULL<" + actions(*plan) + ">").c_str());
  QCOMPARE((*plan)["flag"].get<int>(), 1);
}

void OfflinePlannerTest::plans_each_task_pattern_data() {
  QTest::addColumn<QString>("task");
  QTest::addColumn<QString>("expected");
  QTest::newRow("pick")
      << "Pick up the mug."
      << "move_to([0.410, 0.120, 0.130])\nmove_to([0.410, 0.120, 0.030])\ngrasp('mug')\nmove_to([0.410, 0.120, 0.130])\n";
  // The mug's marker sits 0.03 above its base; the plate's top is at 0.02; 0.01 clearance.
  QTest::newRow("put X on Y")
      << "put the mug on the plate"
      << "move_to([0.410, 0.120, 0.130])\nmove_to([0.410, 0.120, 0.030])\ngrasp('mug')\nmove_to([0.410, 0.120, 0.130])\n"
         "move_to([0.550, -0.150, 0.160])\nmove_to([0.550, -0.150, 0.060])\nrelease()\nmove_to([0.550, -0.150, 0.160])\n";
  QTest::newRow("place X at position")
      << "Place the mug at [0.3, 0.2, 0.05]"
      << "move_to([0.410, 0.120, 0.130])\nmove_to([0.410, 0.120, 0.030])\ngrasp('mug')\nmove_to([0.410, 0.120, 0.130])\n"
         "move_to([0.300, 0.200, 0.150])\nmove_to([0.300, 0.200, 0.050])\nrelease()\nmove_to([0.300, 0.200, 0.150])\n";
  QTest::newRow("position in centimetres")
      << "move the mug to (30, 20, 5) cm"
      << "move_to([0.410, 0.120, 0.130])\nmove_to([0.410, 0.120, 0.030])\ngrasp('mug')\nmove_to([0.410, 0.120, 0.130])\n"
         "move_to([0.300, 0.200, 0.150])\nmove_to([0.300, 0.200, 0.050])\nrelease()\nmove_to([0.300, 0.200, 0.150])\n";
  QTest::newRow("fragile object gets the gentle force")
      << "pick up the wine glass"
      << "move_to([0.600, 0.000, 0.180])\nmove_to([0.600, 0.000, 0.080])\ngrasp(5)\nmove_to([0.600, 0.000, 0.180])\n";
  QTest::newRow("hang X on Y")
      << "hang the mug on the hook"
      << "move_to([0.410, 0.120, 0.130])\nmove_to([0.410, 0.120, 0.030])\ngrasp('mug')\nmove_to([0.410, 0.120, 0.130])\n"
         "move_to([0.410, 0.120, 0.500])\n"  // rises first: the hook is far higher
         "move_to([0.700, -0.300, 0.500])\nmove_to([0.700, -0.300, 0.400])\nmove_to([0.700, -0.300, 0.370])\nrelease()\n"
         "move_to([0.600, -0.300, 0.370])\nmove_to([0.600, -0.300, 0.470])\n";
  QTest::newRow("move Y then a second clause with 'it'")
      << "Move the mug 10 cm to the left, then rotate it by 90 degrees"
      << "move_to([0.410, 0.120, 0.130])\nmove_to([0.410, 0.120, 0.030])\ngrasp('mug')\nmove_to([0.410, 0.120, 0.130])\n"
         "move_to([0.410, 0.220, 0.130])\nmove_to([0.410, 0.220, 0.030])\nrelease()\nmove_to([0.410, 0.220, 0.130])\n"
         "move_to([0.410, 0.220, 0.130])\nmove_to([0.410, 0.220, 0.030])\ngrasp('mug')\nmove_to([0.410, 0.220, 0.130])\n"
         "rotate(90)\nmove_to([0.410, 0.220, 0.030])\nrelease()\nmove_to([0.410, 0.220, 0.130])\n";
  QTest::newRow("pick, rotate while held, release")
      << "grab object 1 and turn it 45 degrees clockwise; release"
      << "move_to([0.410, 0.120, 0.130])\nmove_to([0.410, 0.120, 0.030])\ngrasp('mug')\nmove_to([0.410, 0.120, 0.130])\n"
         "rotate(-45)\nrelease()\n";
}

void OfflinePlannerTest::plans_each_task_pattern() {
  QFETCH(QString, task);
  QFETCH(QString, expected);
  auto plan = gw::models::planOffline(tabletopContext(task.toStdString()));
  QVERIFY2(plan.ok(), plan.error().c_str());
  QCOMPARE(QString::fromStdString(actions(*plan)), expected);
  QVERIFY2((*plan)["issues"].empty(), (*plan)["issues"].dump().c_str());
  QCOMPARE((*plan)["flag"].get<int>(), 1);
  QCOMPARE((*plan)["task_steps"][0]["step_id"].get<int>(), 1);
}

void OfflinePlannerTest::refuses_what_it_cannot_do_safely_data() {
  QTest::addColumn<QString>("task");
  QTest::addColumn<QString>("issue");
  QTest::addColumn<int>("steps");
  QTest::newRow("unknown object") << "pick up the banana" << "no known object named" << 0;
  QTest::newRow("no action") << "the mug is nice" << "no action word" << 0;
  QTest::newRow("target outside the safe zone") << "place the mug at [1.4, 0.2, 0.1]" << "outside the safe zone" << 0;
  QTest::newRow("put without a target") << "put the mug" << "no known object to put it on" << 0;
  QTest::newRow("second pick while holding") << "pick up the mug then pick up the plate" << "while holding the mug" << 4;
  QTest::newRow("release with nothing held") << "release" << "nothing is held" << 0;
  QTest::newRow("one good clause, one bad") << "pick up the mug, then put it on the sofa" << "no known object to put it on" << 4;
}

void OfflinePlannerTest::refuses_what_it_cannot_do_safely() {
  QFETCH(QString, task);
  QFETCH(QString, issue);
  QFETCH(int, steps);
  auto plan = gw::models::planOffline(tabletopContext(task.toStdString()));
  QVERIFY2(plan.ok(), plan.error().c_str());
  QCOMPARE((*plan)["flag"].get<int>(), 0);
  QCOMPARE(static_cast<int>((*plan)["task_steps"].size()), steps);
  QVERIFY2((*plan)["issues"].dump().find(issue.toStdString()) != std::string::npos, (*plan)["issues"].dump().c_str());
}

void OfflinePlannerTest::answers_satisfy_both_vlm_schemas() {
  for (const char* file : {"vlm_direct.schema.json", "vlm_iterative.schema.json"}) {
    auto schema = gw::models::JsonSchema::fromJson(gw::test::promptSchema(file), file);
    for (const char* task : {"put the mug on the plate", "pick up the banana", "hang the mug on the hook"}) {
      auto plan = gw::models::planOffline(tabletopContext(task));
      const auto problems = schema->validate(*plan);
      QVERIFY2(problems.empty(), (std::string(file) + ": " + (problems.empty() ? "" : problems[0])).c_str());
    }
  }
  auto plan = gw::models::planOffline(tabletopContext("pick up the mug"));
  QCOMPARE((*plan)["scene_description"]["objects"].size(), std::size_t(4));
  QCOMPARE((*plan)["scene_description"]["objects"][2]["position"], json({0.6, 0.0, 0.08}));
}

void OfflinePlannerTest::answers_through_the_backend_interface_without_claiming_to_be_a_model() {
  gw::models::OfflinePlanner planner;
  gw::models::ChatRequest request;
  request.context = tabletopContext("put the mug on the plate");
  request.responseSchema = gw::test::promptSchema("vlm_direct.schema.json");
  auto reply = planner.chat(request);
  QVERIFY2(reply.ok(), reply.error().c_str());
  QVERIFY2(reply->answerValid(), reply->answerError.c_str());
  QCOMPARE(reply->backend, std::string("offline"));
  QVERIFY(reply->model.find("not a model") != std::string::npos);
  QCOMPARE(json::parse(reply->raw), reply->parsed);
  QCOMPARE(reply->request, request.context);
  QCOMPARE(reply->usage.promptTokens, 0);
  auto again = planner.chat(request);
  QCOMPARE(again->raw, reply->raw);  // deterministic
}

void OfflinePlannerTest::refuses_to_supervise_and_needs_a_context() {
  gw::models::OfflinePlanner planner;
  gw::models::ChatRequest supervise;
  supervise.context = {{"kind", "supervisor"}, {"task", "x"}};
  auto refused = planner.chat(supervise);
  QVERIFY(!refused.ok());
  QVERIFY(refused.error().find("cannot supervise") != std::string::npos);
  auto empty = planner.chat(gw::models::ChatRequest{});
  QVERIFY(!empty.ok());
  QVERIFY(empty.error().find("request context") != std::string::npos);
  json badObject = tabletopContext("pick up the mug");
  badObject["objects"][0].erase("position");
  QVERIFY(!gw::models::planOffline(badObject).ok());
  gw::models::CancelFlag cancel{true};
  gw::models::ChatRequest request;
  request.context = tabletopContext("pick up the mug");
  QVERIFY(planner.chat(request, &cancel).error().find("cancelled") != std::string::npos);
}

void OfflinePlannerTest::reads_clauses_objects_and_numbers_from_task_text() {
  const std::vector<std::string> names{"red cup", "cup", "table_mat"};
  auto parsed = gw::task::parseTask("First pick up the red cup and place it on the table mat. Then move the cup to x=0.2, y=0.1, z=0.3",
                              names, {7, 8, 9});
  QVERIFY2(parsed.problems.empty(), parsed.problems.empty() ? "" : parsed.problems[0].c_str());
  QCOMPARE(parsed.intents.size(), std::size_t(3));
  QCOMPARE(parsed.intents[0].kind, gw::task::IntentKind::Pick);
  QCOMPARE(parsed.intents[0].object, 0);
  QCOMPARE(parsed.intents[1].kind, gw::task::IntentKind::PutOn);
  QCOMPARE(parsed.intents[1].object, 0);
  QCOMPARE(parsed.intents[1].target, 2);
  QCOMPARE(parsed.intents[2].kind, gw::task::IntentKind::PlaceAt);
  QCOMPARE(parsed.intents[2].object, 1);
  QVERIFY(parsed.intents[2].point.isApprox(Eigen::Vector3d(0.2, 0.1, 0.3)));
  // A minus sign before a number is a sign, not a hyphen.
  const auto negative = gw::task::parseTask("place the red cup at [0.4, -0.2, 0.1]", names);
  QCOMPARE(negative.intents.size(), std::size_t(1));
  QVERIFY(negative.intents[0].point.isApprox(Eigen::Vector3d(0.4, -0.2, 0.1)));
  const auto huge = gw::task::parseTask(std::string(10000, 'a'), names);
  QVERIFY(huge.intents.empty());
  QVERIFY(!huge.problems.empty());
}

void OfflinePlannerTest::reads_hostile_task_text_in_time_linear_in_its_length() {
  // Task texts the fuzzer and a reading of the patterns found: runs of digits the number patterns
  // once split every way (a 251-byte task took 3 s), runs of blanks and closing marks after
  // "give me". Each is read (the test's own time limit is the check) and gives its answer.
  const std::vector<std::string> names{"mug", "hand"};
  std::string digits = "put object 2" + std::string(60, '8') + "," + std::string(60, '5') + ", 3";
  auto parsed = gw::task::parseTask(digits, names);
  QVERIFY(parsed.intents.empty());
  QCOMPARE(QString::fromStdString(parsed.problems.at(0)), QStringLiteral("the task text has a number of more than 24 digits"));
  // Numbers of up to 24 digits still read, whatever surrounds them.
  std::string many = "move the mug to x=0.2, y=0.1, z=0.3";
  for (int i = 0; i < 150; ++i) many += " 12345678901234567890,";
  parsed = gw::task::parseTask(many, names);
  QVERIFY(!parsed.intents.empty());
  QVERIFY(parsed.intents[0].point.isApprox(Eigen::Vector3d(0.2, 0.1, 0.3)));
  // Blanks: any run of white space reads as one space.
  parsed = gw::task::parseTask("pick   up\tthe\n\n mug", names);
  QCOMPARE(parsed.intents.size(), std::size_t(1));
  QCOMPARE(parsed.intents[0].object, 0);
  const std::string blanks = "give me the mug" + std::string(3900, ' ') + "x";
  QVERIFY(gw::task::parseTask(blanks, names).intents.size() <= 1);
  std::string marks = "give me the mug";
  while (marks.size() < 3990) marks += " .!?";
  parsed = gw::task::parseTask(marks, names);
  QCOMPARE(parsed.intents.size(), std::size_t(1));
  QCOMPARE(parsed.intents[0].object, 0);
  QCOMPARE(parsed.intents[0].target, 1);
}

GW_TEST_GUILESS_MAIN(OfflinePlannerTest)

}  // namespace offline_planner_test

#include "offline_planner_test.moc"
