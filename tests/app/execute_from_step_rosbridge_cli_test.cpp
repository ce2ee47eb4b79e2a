// `groundwork execute --from-step K+1 --robot rosbridge` against the scripted robot of the
// rosbridge tests on 127.0.0.1 (a real WebSocket peer in this process), on a generated cell whose
// headphone moved (worldgen --change) at a seed no other test uses: the cell perceived and planned
// offline, the changed cell perceived, the plan re-planned after step K = 1 and approved with
// --from-step 2. The robot is sent exactly steps 2.. with the plan's own ids, the approval id, the
// whole plan's hash, from_step 2 and the prefix's steps and hash (both hashes recomputed from what
// was sent), and runs them to the end; the same
// approval is refused a second time (nothing more is sent). A link dropped after the first step
// sent ends the run (exit 1) and the approval is used all the same. An approval given without
// --from-step, a prefix step edited after the approval (with its recorded hash forged to match),
// and a watch before the first step to run are refused before anything is sent; a watch at step
// K+1 that sees the headphone back where it was stops the run before anything is sent (exit 3).
#include "support/groundwork_process.h"
#include "support/rosbridge_execute.h"
#include "support/rosbridge_test_server.h"
#include "support/test_main.h"

#include <QCryptographicHash>
#include <QDir>
#include <QFile>
#include <QtTest>
#include <nlohmann/json.hpp>

#include <fstream>

namespace execute_from_step_rosbridge_cli_test {

namespace {

using gw::test::groundwork;
using gw::test::readJson;
using gw::test::Run;
using gw::test::tmpPath;
using gw::test::writeJson;
using nlohmann::json;

std::string sha256(const std::string& text) {
  return QCryptographicHash::hash(QByteArray::fromStdString(text), QCryptographicHash::Sha256).toHex().toStdString();
}

std::vector<json> events(const QString& out) {
  std::vector<json> lines;
  for (const QString& line : out.split('\n', Qt::SkipEmptyParts)) {
    json j = json::parse(line.toStdString(), nullptr, false);
    if (j.is_object()) lines.push_back(std::move(j));
  }
  return lines;
}

// The std_msgs/String payloads published on the plan topic.
std::vector<json> planMessages(const gw::test::RosbridgeTestServer& server) {
  std::vector<json> out;
  for (const json& msg : server.published("/groundwork/plan"))
    if (msg.is_object() && msg.contains("data") && msg["data"].is_string())
      out.push_back(json::parse(msg["data"].get<std::string>(), nullptr, false));
  return out;
}

}  // namespace

class ExecuteFromStepRosbridgeCliTest : public QObject {
  Q_OBJECT

  QString dir_, task_, config_;

  // approve --from-step `from` (none: a whole-plan approval) of `plan` on the changed scene.
  QString approve(const QString& plan, const QString& from, const QString& scene = QString()) {
    return gw::test::approveAsAlice(plan, scene.isEmpty() ? dir_ + "/cp/scene.json" : scene, task_, config_,
                                    from.isEmpty() ? QStringList() : QStringList{"--from-step", from});
  }

  // execute of `plan` with `approval` on the test peer, its statuses recorded.
  Run executeOn(gw::test::RosbridgeTestServer& server, const QString& plan, const QString& approval,
                const QStringList& extra, std::vector<json>& statuses) {
    return gw::test::executeOnRosbridge(
        server, QStringList{"execute", "--plan", plan, "--approval", approval, "--config-dir", config_} + extra,
        statuses, 300);  // a status the robot might still publish would be seen by then
  }

  static std::vector<std::string> idsFrom(const json& plan, std::size_t first) {
    std::vector<std::string> ids;
    for (std::size_t i = first; i < plan["task_steps"].size(); ++i) ids.push_back(plan["task_steps"][i]["step_id"]);
    return ids;
  }

  static std::vector<std::string> stepsReported(const std::vector<json>& statuses, const std::string& state) {
    std::vector<std::string> ids;
    for (const json& s : statuses)
      if (s.value("state", "") == state) ids.push_back(s.value("step_id", ""));
    return ids;
  }

 private slots:
  void initTestCase() {
    QDir(tmpPath("xdg_data")).removeRecursively();
    qputenv("XDG_DATA_HOME", tmpPath("xdg_data").toUtf8());
    qputenv("XDG_CONFIG_HOME", tmpPath("xdg_config").toUtf8());
    config_ = tmpPath("config");
    dir_ = tmpPath("cell_4242");
    QDir(dir_).removeRecursively();
    Run r = groundwork({"worldgen", "--task", "1", "--seed", "4242", "--change", "headphone:0.04,0.03", "--out", dir_});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    task_ = QString::fromStdString(readJson(dir_ + "/scene.json")["task"].get<std::string>());
    r = groundwork({"perceive", "--scene", dir_ + "/scene.json", "--out", dir_ + "/p"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    r = groundwork({"perceive", "--scene", dir_ + "/changed/scene.json", "--out", dir_ + "/cp"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    r = groundwork({"plan", "--scene", dir_ + "/p/scene.json", "--image", dir_ + "/p/annotated.png", "--task", task_,
                    "--backend", "offline", "--no-archive", "--out", dir_ + "/p"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
    r = groundwork({"replan", "--session", dir_ + "/p", "--scene", dir_ + "/cp/scene.json", "--image",
                    dir_ + "/cp/annotated.png", "--after-step", "1", "--backend", "offline", "--no-archive", "--out",
                    dir_ + "/r"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
    const json plan = readJson(dir_ + "/r/plan.json");
    QVERIFY(plan.is_object() && plan["task_steps"].size() >= 3);
    QCOMPARE(plan["executed_prefix"]["executed"].get<int>(), 1);
    const json diff = readJson(dir_ + "/r/diff.json");
    QVERIFY2(!diff["changed"].empty() || !diff["added"].empty(), qPrintable(QString::fromStdString(diff.dump())));
  }

  void the_robot_is_sent_exactly_the_steps_after_the_prefix_and_the_approval_runs_once() {
    const QString planPath = dir_ + "/r/plan.json";
    const QString approval = approve(planPath, "2");
    QVERIFY(!approval.isEmpty());
    const json a = readJson(approval);
    gw::test::RosbridgeTestServer server;
    QVERIFY(server.listen());
    std::vector<json> statuses;
    Run r = executeOn(server, planPath, approval, {"--from-step", "2"}, statuses);
    QVERIFY2(r.exitCode == 0, qPrintable(QString::number(r.exitCode) + "\n" + r.out + r.err));

    const json plan = readJson(planPath);
    const std::vector<json> sent = planMessages(server);
    QCOMPARE(sent.size(), std::size_t(1));
    const json& m = sent[0];
    QCOMPARE(m["approval_id"].get<std::string>(), a["approval_id"].get<std::string>());
    QCOMPARE(m["plan_sha256"].get<std::string>(), a["plan_sha256"].get<std::string>());
    QCOMPARE(m["from_step"].get<int>(), 2);
    QCOMPARE(m["steps_total"].get<std::size_t>(), plan["task_steps"].size());
    // The prefix as the robot got it before: its hash, and with the steps sent, the whole plan's.
    QCOMPARE(m["prefix_steps"].size(), std::size_t(1));
    QCOMPARE(m["prefix_steps"][0]["step_id"], plan["task_steps"][0]["step_id"]);
    json prefix = json::array(), whole = json::array();
    for (const json& s : m["prefix_steps"]) prefix.push_back({s["step_id"], s["action"]});
    whole = prefix;
    for (const json& s : m["task_steps"]) whole.push_back({s["step_id"], s["action"]});
    QCOMPARE(m["prefix_sha256"].get<std::string>(), sha256(prefix.dump()));
    QCOMPARE(m["plan_sha256"].get<std::string>(), sha256(whole.dump()));
    const std::vector<std::string> expected = idsFrom(plan, 1);
    std::vector<std::string> ids;
    for (const json& s : m["task_steps"]) ids.push_back(s["step_id"]);
    QCOMPARE(ids, expected);
    QCOMPARE(ids.front(), std::string("2"));
    // The start service names the same approval; the robot ran exactly those steps, by their ids.
    const auto starts = server.serviceCalls("/groundwork/start");
    QCOMPARE(starts.size(), std::size_t(1));
    QCOMPARE(starts[0]["args"]["approval_id"].get<std::string>(), a["approval_id"].get<std::string>());
    QCOMPARE(stepsReported(statuses, "done"), expected);
    QCOMPARE(stepsReported(statuses, "finished").size(), std::size_t(1));
    // The events number the plan's own steps: the first one started is step 2.
    const auto lines = events(r.out);
    int first = -1;
    for (const json& e : lines)
      if (e.value("event", "") == "step_started") {
        first = e["step"].get<int>();
        QCOMPARE(e["step_id"].get<std::string>(), std::string("2"));
        break;
      }
    QCOMPARE(first, 2);
    QVERIFY2(r.out.contains("from step 2"), qPrintable(r.out));

    // The same approval a second time: refused by the ledger, nothing more is sent.
    server.clearReceived();
    statuses.clear();
    r = executeOn(server, planPath, approval, {"--from-step", "2"}, statuses);
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("already used"), qPrintable(r.err));
    QCOMPARE(server.count("publish", "/groundwork/plan"), 0);
    QCOMPARE(server.count("call_service", "/groundwork/start"), 0);
    QVERIFY(statuses.empty());
  }

  void a_link_dropped_after_the_first_step_sent_ends_the_run_and_uses_the_approval() {
    const QString planPath = dir_ + "/r/plan.json";
    const QString approval = approve(planPath, "2");
    QVERIFY(!approval.isEmpty());
    gw::test::RosbridgeTestServer server;
    QVERIFY(server.listen());
    server.setArm(gw::test::ArmScript::DropAfterStep, 1);  // the first step it was sent: step 2
    std::vector<json> statuses;
    Run r = executeOn(server, planPath, approval, {"--from-step", "2"}, statuses);
    QVERIFY2(r.exitCode == 1, qPrintable(QString::number(r.exitCode) + "\n" + r.out + r.err));
    const auto lines = events(r.out);
    QVERIFY(!lines.empty());
    QCOMPARE(lines.back().value("event", ""), std::string("link_lost"));
    QVERIFY2(lines.back().value("message", "").find("after step 2 was done") != std::string::npos, qPrintable(r.out));
    QVERIFY(!r.out.contains("\"finished\""));
    // Used as a whole run's approval is: a second execute is refused before anything is sent.
    server.setArm(gw::test::ArmScript::Execute);
    server.clearReceived();
    statuses.clear();
    r = executeOn(server, planPath, approval, {"--from-step", "2"}, statuses);
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("already used"), qPrintable(r.err));
    QCOMPARE(server.count("publish", "/groundwork/plan"), 0);
  }

  void what_was_not_approved_for_this_start_is_refused_before_anything_is_sent() {
    const QString planPath = dir_ + "/r/plan.json";
    gw::test::RosbridgeTestServer server;
    QVERIFY(server.listen());
    std::vector<json> statuses;

    // The first plan's whole-plan approval does not run from step 2: the state is bound.
    const QString whole = approve(dir_ + "/p/session.json", QString(), dir_ + "/p/scene.json");
    QVERIFY(!whole.isEmpty());
    Run r = executeOn(server, dir_ + "/p/session.json", whole, {"--from-step", "2"}, statuses);
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("verifier settings"), qPrintable(r.err));

    // A prefix step edited after the approval, its recorded hash forged to match the edit.
    const QString approval = approve(planPath, "2");
    QVERIFY(!approval.isEmpty());
    json plan = readJson(planPath);
    plan["task_steps"][0]["action"] = "move_to([0.3, 0.0, 0.4])";
    json prefix = json::array({json::array({plan["task_steps"][0]["step_id"], plan["task_steps"][0]["action"]})});
    plan["executed_prefix"]["steps_sha256"] = sha256(prefix.dump());
    const QString edited = dir_ + "/r/edited.json";
    writeJson(edited, plan);
    r = executeOn(server, edited, approval, {"--from-step", "2"}, statuses);
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("refused"), qPrintable(r.err));
    QVERIFY2(r.err.contains("plan changed"), qPrintable(r.err));
    // The same edit without the forged hash: refused as not the re-plan's executed steps.
    plan["executed_prefix"] = readJson(planPath)["executed_prefix"];
    writeJson(edited, plan);
    r = executeOn(server, edited, approval, {"--from-step", "2"}, statuses);
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("not the executed steps"), qPrintable(r.err));

    // A watch taken before the first step to run is refused as a usage error.
    r = executeOn(server, planPath, approval, {"--from-step", "2", "--watch", dir_ + "/cp/scene.json",
                                               "--watch-after-step", "0"}, statuses);
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("--watch-after-step 0"), qPrintable(r.err));
    QCOMPARE(server.count("publish", "/groundwork/plan"), 0);
    QCOMPARE(server.count("call_service", "/groundwork/start"), 0);
    QVERIFY(statuses.empty());

    // None of that used the approval: it still runs from step 2 (the edits refused first).
    r = executeOn(server, planPath, approval, {"--from-step", "2"}, statuses);
    QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
  }

  void a_watch_from_the_first_step_to_run_stops_before_anything_is_sent() {
    const QString planPath = dir_ + "/r/plan.json";
    gw::test::RosbridgeTestServer server;
    QVERIFY(server.listen());
    std::vector<json> statuses;
    // The headphone back where it was before the change: 5 cm from the approved view.
    QString approval = approve(planPath, "2");
    QVERIFY(!approval.isEmpty());
    Run r = executeOn(server, planPath, approval,
                      {"--from-step", "2", "--watch", dir_ + "/p/scene.json", "--watch-after-step", "1"}, statuses);
    QVERIFY2(r.exitCode == 3, qPrintable(QString::number(r.exitCode) + "\n" + r.out + r.err));
    QVERIFY(r.out.contains("\"scene_changed\""));
    QVERIFY2(r.out.contains("stopped before step 2") && r.out.contains("nothing was sent"), qPrintable(r.out));
    QCOMPARE(server.count("publish", "/groundwork/plan"), 0);
    QVERIFY(statuses.empty());
    // The approved view itself, after step 2: the robot runs on to the end.
    approval = approve(planPath, "2");
    QVERIFY(!approval.isEmpty());
    server.clearReceived();
    r = executeOn(server, planPath, approval,
                  {"--from-step", "2", "--watch", dir_ + "/cp/scene.json", "--watch-after-step", "2"}, statuses);
    QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
    QVERIFY(!r.out.contains("scene_changed"));
    QCOMPARE(server.stopsReceived(), 0);
    QCOMPARE(stepsReported(statuses, "done"), idsFrom(readJson(planPath), 1));
  }
};

GW_TEST_GUILESS_MAIN(ExecuteFromStepRosbridgeCliTest)

}  // namespace execute_from_step_rosbridge_cli_test

#include "execute_from_step_rosbridge_cli_test.moc"
