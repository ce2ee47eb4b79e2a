// Headless approval and execution as an operator scripts them: perceive the bundled sample, plan
// it offline, approve, execute on the simulated arm; and every way a plan must be refused (no
// approval, edited after approval, another scene, a verifier finding, an unreachable target)
// ends with a message, exit 1 and not one execution event.
#include "support/groundwork_process.h"

#include <QtTest>
#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

namespace {

using gw::test::groundwork;
using gw::test::Run;
using gw::test::tmpPath;

std::string readText(const QString& path) {
  std::ifstream in(path.toStdString());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void writeText(const QString& path, const std::string& text) {
  std::ofstream(path.toStdString()) << text;
}

// The JSON lines of an execute run's stdout.
std::vector<nlohmann::json> events(const Run& r) {
  std::vector<nlohmann::json> out;
  for (const QString& line : r.out.split('\n', Qt::SkipEmptyParts))
    out.push_back(nlohmann::json::parse(line.toStdString(), nullptr, false));
  return out;
}

const char* kTask = "pick up the mug and place it at [0.4, 0.2, 0.1]";

}  // namespace

class ApproveExecuteTest : public QObject {
  Q_OBJECT

  QString dir_, scene_, plan_, approval_;

 private slots:
  void initTestCase() {
    dir_ = tmpPath("sample");
    Run r = groundwork({"perceive", "--scene", gw::test::sourcePath("resources/samples/mug_scene.json"),
                        "--out", dir_});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    scene_ = dir_ + "/scene.json";
    r = groundwork({"plan", "--scene", scene_, "--image", dir_ + "/annotated.png", "--task", kTask,
                    "--backend", "offline", "--no-archive", "--out", dir_});
    QVERIFY2(r.exitCode == 0 && r.out.contains("\"accepted\""), qPrintable(r.out + r.err));
    plan_ = dir_ + "/session.json";
    approval_ = dir_ + "/approval.json";
    r = groundwork({"approve", "--plan", plan_, "--scene", scene_, "--task", kTask, "--operator",
                    "alice", "--out", approval_});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  }

  void the_approval_binds_the_plan_hash_the_scene_and_the_operator() {
    const auto a = nlohmann::json::parse(readText(approval_));
    QCOMPARE(a["operator"].get<std::string>(), std::string("alice"));
    QCOMPARE(a["approval_id"].get<std::string>().size(), std::size_t(32));
    QCOMPARE(a["plan_sha256"].get<std::string>().size(), std::size_t(64));
    QCOMPARE(a["scene"].get<std::string>(), scene_.toStdString());
    QCOMPARE(a["steps"].get<int>(), 8);
  }

  void an_approved_plan_runs_to_the_end_on_the_simulated_arm() {
    const Run r = groundwork({"execute", "--plan", plan_, "--approval", approval_, "--robot", "sim"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto e = events(r);
    QVERIFY(e.size() >= 2);
    QCOMPARE(e.front()["event"].get<std::string>(), std::string("started"));
    QCOMPARE(e.back()["event"].get<std::string>(), std::string("finished"));
    int done = 0;
    for (const auto& x : e) done += x["event"] == "step_done" ? 1 : 0;
    QCOMPARE(done, 8);
  }

  void a_plan_edited_after_approval_is_refused_before_anything_runs() {
    std::string text = readText(plan_);
    const auto at = text.find("0.400, 0.200, 0.100");
    QVERIFY(at != std::string::npos);
    text.replace(at, 19, "0.400, 0.200, 0.050");
    const QString edited = dir_ + "/edited.json";
    writeText(edited, text);
    const Run r = groundwork({"execute", "--plan", edited, "--approval", approval_, "--robot", "sim"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("the plan changed after approval"), qPrintable(r.err));
    QVERIFY(events(r).empty());
  }

  void a_missing_or_forged_approval_is_refused() {
    Run r = groundwork({"execute", "--plan", plan_, "--approval", dir_ + "/none.json", "--robot", "sim"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY(events(r).empty());
    auto a = nlohmann::json::parse(readText(approval_));
    a["plan_sha256"] = std::string(64, '0');
    writeText(dir_ + "/forged.json", a.dump());
    r = groundwork({"execute", "--plan", plan_, "--approval", dir_ + "/forged.json", "--robot", "sim"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("refused"), qPrintable(r.err));
    QVERIFY(events(r).empty());
  }

  void another_scene_than_the_approved_one_is_refused() {
    std::string scene = readText(scene_);
    const QString other = dir_ + "/other_scene.json";
    writeText(other, scene + " ");
    const Run r = groundwork({"execute", "--plan", plan_, "--approval", approval_, "--scene", other,
                              "--robot", "sim"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("is not the scene"), qPrintable(r.err));
    QVERIFY(events(r).empty());
  }

  void approve_refuses_a_plan_the_verifier_rejects_data() {
    QTest::addColumn<QString>("action");
    QTest::addColumn<QString>("expected");
    QTest::newRow("too much force") << "grasp(40)" << "force";
    QTest::newRow("beyond the arm's reach") << "move_to([0.95, 0.95, 0.9])" << "unreachable";
    QTest::newRow("not an action") << "fly_to([0.5, 0.3, 0.2])" << "unknown_function";
  }
  void approve_refuses_a_plan_the_verifier_rejects() {
    QFETCH(QString, action);
    QFETCH(QString, expected);
    const nlohmann::json plan = {
        {"task_steps",
         {{{"step_id", "1"}, {"action", "move_to([0.5, 0.3, 0.2])"}},
          {{"step_id", "2"}, {"action", action.toStdString()}}}}};
    const QString path = dir_ + "/bad_plan.json";
    writeText(path, plan.dump());
    const QString out = dir_ + "/bad_approval.json";
    QFile::remove(out);
    const Run r = groundwork({"approve", "--plan", path, "--scene", scene_, "--operator", "bob",
                              "--out", out});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("not approved") && r.err.contains(expected), qPrintable(r.err));
    QVERIFY(!QFile::exists(out));
  }

  void an_injected_fault_fails_its_step_and_exits_non_zero() {
    writeText(dir_ + "/faults.json", R"({"missed_grasp_step": "3"})");
    const Run r = groundwork({"execute", "--plan", plan_, "--approval", approval_, "--robot", "sim",
                              "--faults", dir_ + "/faults.json"});
    QCOMPARE(r.exitCode, 1);
    const auto e = events(r);
    QVERIFY(!e.empty());
    QCOMPARE(e.back()["event"].get<std::string>(), std::string("step_failed"));
    QCOMPARE(e.back()["step_id"].get<std::string>(), std::string("3"));
  }

  void an_unreachable_rosbridge_server_ends_in_a_stated_stop() {
    const Run r = groundwork({"execute", "--plan", plan_, "--approval", approval_, "--robot",
                              "rosbridge", "--url", "ws://127.0.0.1:1", "--timeout", "2"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("no end of execution"), qPrintable(r.err));
    QVERIFY(events(r).empty());
  }

  void bad_usage_exits_2() {
    QCOMPARE(groundwork({"execute", "--plan", plan_, "--approval", approval_}).exitCode, 2);
    QCOMPARE(groundwork({"execute", "--plan", plan_, "--approval", approval_, "--robot", "ur5"}).exitCode, 2);
    QCOMPARE(groundwork({"approve", "--plan", plan_, "--scene", scene_}).exitCode, 2);
  }
};

QTEST_GUILESS_MAIN(ApproveExecuteTest)
#include "approve_execute_test.moc"
