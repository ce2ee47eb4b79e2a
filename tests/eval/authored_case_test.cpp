// Evaluation cases authored from a perceived scene: what the case folder holds, the cases that
// are refused (a task whose goal cannot be read, a reference that fails the verifier or misses the
// goal), and `eval --cases` running an authored case through the loop beside generated cells.
#include "document/input_source.h"
#include "document/scene_state.h"
#include "eval/authored_case.h"
#include "eval/campaign.h"
#include "plan/plan.h"
#include "support/scratch.h"
#include "support/test_main.h"
#include "worldgen/writer.h"

#include <QtTest/QtTest>

#include <filesystem>
#include <fstream>

namespace authored_case_test {

namespace fs = std::filesystem;
using namespace gw;
using nlohmann::json;

namespace {

std::string scratch(const std::string& name) {
  const fs::path dir = fs::path(gw::test::scratchDir()) / name;
  fs::remove_all(dir);
  return dir.string();
}

json readJson(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in, nullptr, false);
}

// A generated work cell of `task`, perceived as the workbench would hold it.
struct Perceived {
  perception::PerceptionResult result;
  plan::Scene scene;
  json truth;
};

// As the workbench perceives it: opened through the input registry, perceived by perceiveFrame.
Perceived perceiveCell(int task, const std::string& dir) {
  worldgen::WorldgenOptions w;
  w.task = task;
  w.seed = 7;
  if (auto st = worldgen::writeWorkCell(w, dir); !st) qFatal("%s", st.error().c_str());
  auto input = document::openInput({dir + "/scene.json"});
  if (!input) qFatal("%s", input.error().c_str());
  auto state = document::perceiveFrame(*input, 0, perception::PerceptionOptions{});
  if (!state) qFatal("%s", state.error().c_str());
  Perceived p;
  p.result = (*state)->perception();
  p.scene = (*state)->planScene();
  p.truth = readJson(dir + "/truth.json");
  return p;
}

plan::Plan planOf(const json& j) {
  auto p = plan::planFromJson(j, "test plan");
  if (!p) qFatal("%s", p.error().c_str());
  return *p;
}

}  // namespace

class AuthoredCaseTest : public QObject {
  Q_OBJECT

  Perceived cell_;

 private slots:
  void initTestCase() { cell_ = perceiveCell(2, scratch("cell")); }

  void a_case_holds_the_perceived_scene_the_task_and_the_reference_plan() {
    const std::string dir = scratch("cases/headphone_to_spot");
    eval::AuthoredCase c{cell_.truth["task_text"].get<std::string>(), planOf(cell_.truth["reference_plan"])};
    const Status st = eval::writeAuthoredCase(dir, c, cell_.result, cell_.scene);
    QVERIFY2(st.ok(), st.ok() ? "" : st.error().c_str());
    for (const char* f : {"truth.json", "rgb.png", "perceived/scene.json", "perceived/annotated.png"})
      QVERIFY2(fs::exists(fs::path(dir) / f), f);
    const json truth = readJson(dir + "/truth.json");
    QCOMPARE(truth["truth"].get<std::string>(), std::string("authored"));
    QCOMPARE(truth["task"].get<int>(), 0);
    QCOMPARE(truth["task_text"], cell_.truth["task_text"]);
    QCOMPARE(truth["reference_plan"]["task_steps"].size(), cell_.truth["reference_plan"]["task_steps"].size());
    QCOMPARE(truth["goal"][0]["kind"].get<std::string>(), std::string("at"));
    QCOMPARE(truth["goal"][0]["object"].get<std::string>(), std::string("headphone"));
    bool headphone = false;
    for (const auto& o : truth["objects"])
      if (o["name"] == "headphone") {
        headphone = true;
        QVERIFY(o["points"].size() > 50);
        QVERIFY(o["reference_point"].is_array());
      }
    QVERIFY(headphone);
  }

  void a_case_whose_goal_cannot_be_read_or_reached_is_refused_with_the_reason() {
    const json reference = cell_.truth["reference_plan"];
    const std::string task = cell_.truth["task_text"].get<std::string>();
    auto refused = [&](const std::string& taskText, const plan::Plan& p) {
      const Status st = eval::writeAuthoredCase(scratch("refused"), {taskText, p}, cell_.result, cell_.scene);
      return st.ok() ? std::string() : st.error();
    };
    QVERIFY(refused("make it nice", planOf(reference)).find("cannot be read") != std::string::npos);
    json shortened = reference;  // only the approach: every step runs, the headphone stays where it is
    shortened["task_steps"] = json::array({reference["task_steps"][0]});
    const std::string missed = refused(task, planOf(shortened));
    QVERIFY2(missed.find("does not reach the task's goal") != std::string::npos, missed.c_str());
    json tooHard = reference;
    for (auto& step : tooHard["task_steps"])
      if (step["action"].get<std::string>().rfind("grasp", 0) == 0) step["action"] = "grasp('headphone', force=200)";
    QVERIFY(refused(task, planOf(tooHard)).find("must pass the verifier") != std::string::npos);
    QVERIFY(refused(task, plan::Plan{}).find("needs a plan") != std::string::npos);
    QVERIFY(!fs::exists(fs::path(scratch("refused")) / "truth.json"));
  }

  void eval_runs_authored_cases_beside_the_generated_cells() {
    const std::string cases = scratch("campaign_cases");
    eval::AuthoredCase c{cell_.truth["task_text"].get<std::string>(), planOf(cell_.truth["reference_plan"])};
    QVERIFY(eval::writeAuthoredCase(cases + "/spot", c, cell_.result, cell_.scene).ok());
    auto found = eval::findAuthoredCases(cases);
    QVERIFY2(found.ok(), found.ok() ? "" : found.error().c_str());
    QCOMPARE(found->size(), std::size_t(1));

    eval::CampaignOptions o;
    o.tasks = {1};
    o.cases = *found;
    o.systems = {"grounded", "no-2d"};
    o.out = scratch("campaign_out");
    auto results = eval::runCampaign(o);
    QVERIFY2(results.ok(), results.ok() ? "" : results.error().c_str());
    QCOMPARE((*results)["trials"].size(), std::size_t(4));
    const json& authored = (*results)["table"]["grounded"]["task0"];
    QCOMPARE(authored["tsr"].get<double>(), 1.0);
    QVERIFY(authored["rouge_l"].get<double>() > 0.99);
    QVERIFY(authored["miou"].get<double>() > 0.3);
    QCOMPARE((*results)["table"]["no-2d"]["task0"]["tsr"].get<double>(), 0.0);
    QVERIFY((*results)["table"]["grounded"].contains("task1"));
    QVERIFY(fs::exists(o.out + "/trials/case_spot_grounded.json"));
    std::ifstream table(o.out + "/table.md");
    const std::string md((std::istreambuf_iterator<char>(table)), std::istreambuf_iterator<char>());
    QVERIFY(md.find("Authored TSR") != std::string::npos);
    QVERIFY(md.find("not against an exact ground truth") != std::string::npos);
  }

  void a_folder_without_cases_is_an_error_naming_it() {
    const std::string empty = scratch("no_cases");
    fs::create_directories(empty);
    auto found = eval::findAuthoredCases(empty);
    QVERIFY(!found.ok());
    QVERIFY(found.error().find(empty) != std::string::npos);
    QVERIFY(!eval::findAuthoredCases(empty + "/missing").ok());
  }
};

GW_TEST_GUILESS_MAIN(AuthoredCaseTest)

}  // namespace authored_case_test

#include "authored_case_test.moc"
