// `groundwork execute --robot rosbridge --watch SCENE --watch-after-step K` against the scripted
// robot of the rosbridge tests on 127.0.0.1 (a real WebSocket peer in this process): the mug
// sample perceived, planned offline and approved. A newer view with the mug moved 5 cm gives the
// scene_changed event, a stop published the moment step K is reported done, no report of step K+1
// running from the robot, and exit 3; the same view unchanged lets the robot run the plan to the
// end. A watch before any step (K = 0) sends nothing at all.
#include "support/changed_cells.h"
#include "support/groundwork_process.h"
#include "support/rosbridge_execute.h"
#include "support/rosbridge_test_server.h"
#include "support/test_main.h"

#include <QDir>
#include <QtTest>
#include <nlohmann/json.hpp>

#include <fstream>
#include <memory>

namespace execute_watch_rosbridge_cli_test {

namespace {

using gw::test::groundwork;
using gw::test::readJson;
using gw::test::Run;
using gw::test::tmpPath;
using gw::test::writeJson;
using nlohmann::json;

const char* kTask = "pick up the mug and place it at [0.4, 0.2, 0.1]";

}  // namespace

class ExecuteWatchRosbridgeCliTest : public QObject {
  Q_OBJECT

  QString dir_, scene_, plan_;

  QString approve() { return gw::test::approveAsAlice(plan_, scene_, kTask, dir_ + "/config"); }

  // execute of the approved plan on the test peer, its statuses recorded.
  Run executeOn(gw::test::RosbridgeTestServer& server, const QStringList& extra, std::vector<json>& statuses) {
    const QString approval = approve();
    if (approval.isEmpty()) return Run{};
    return gw::test::executeOnRosbridge(
        server, QStringList{"execute", "--plan", plan_, "--approval", approval, "--config-dir", dir_ + "/config"} + extra,
        statuses, 600);  // a step the robot might still have begun would be reported by then
  }

  static int reports(const std::vector<json>& statuses, const std::string& state, const std::string& stepId) {
    int n = 0;
    for (const json& s : statuses) n += s.value("state", "") == state && s.value("step_id", "") == stepId ? 1 : 0;
    return n;
  }

 private slots:
  void initTestCase() {
    QDir(tmpPath("xdg_data")).removeRecursively();
    qputenv("XDG_DATA_HOME", tmpPath("xdg_data").toUtf8());
    qputenv("XDG_CONFIG_HOME", tmpPath("xdg_config").toUtf8());
    dir_ = tmpPath("mug");
    Run r = groundwork({"perceive", "--scene", gw::test::sourcePath("resources/samples/mug_scene.json"), "--out", dir_});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    scene_ = dir_ + "/scene.json";
    r = groundwork({"plan", "--scene", scene_, "--image", dir_ + "/annotated.png", "--task", kTask, "--backend",
                    "offline", "--no-archive", "--out", dir_});
    QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
    plan_ = dir_ + "/session.json";
    const json scene = readJson(scene_);
    QVERIFY(scene.is_object());
    writeJson(dir_ + "/moved.json", gw::test::sceneWithObjectShifted(scene, "mug", 0.05));
  }

  void a_moved_target_sends_a_stop_before_the_robot_begins_the_next_step() {
    gw::test::RosbridgeTestServer server;
    QVERIFY(server.listen());
    server.stepMs = 400;  // a robot's step takes a while; the stop must come before the next begins
    std::vector<json> statuses;
    const Run r = executeOn(server, {"--watch", dir_ + "/moved.json", "--watch-after-step", "1"}, statuses);
    QVERIFY2(r.exitCode == 3, qPrintable(QString::number(r.exitCode) + "\n" + r.out + r.err));
    const auto lines = gw::test::jsonLines(r.out);
    int changed = -1, stopped = -1;
    for (size_t k = 0; k < lines.size(); ++k) {
      const std::string e = lines[k].value("event", "");
      if (e == "scene_changed") changed = static_cast<int>(k);
      if (e == "stopped") stopped = static_cast<int>(k);
    }
    QVERIFY2(changed >= 0 && stopped == changed + 1, qPrintable(r.out));
    const json& c = lines[static_cast<size_t>(changed)];
    QCOMPARE(c["moved"].size(), size_t(1));
    QCOMPARE(c["moved"][0]["name"].get<std::string>(), std::string("mug"));
    QVERIFY(std::abs(c["moved"][0]["by_m"].get<double>() - 0.05) < 1e-3);
    QVERIFY(!c["affected_steps"].empty());
    QVERIFY2(lines[static_cast<size_t>(stopped)].value("message", "").find("stopped before step 2") != std::string::npos,
             qPrintable(r.out));
    QVERIFY(server.stopsReceived() >= 1);  // the stop topic and the stop service
    QCOMPARE(reports(statuses, "done", "1"), 1);
    QCOMPARE(reports(statuses, "running", "2"), 0);  // the robot never began step 2
    QVERIFY2(r.err.contains("mug moved 5.0 cm"), qPrintable(r.err));
  }

  void an_unchanged_view_lets_the_robot_finish() {
    gw::test::RosbridgeTestServer server;
    QVERIFY(server.listen());
    std::vector<json> statuses;
    const Run r = executeOn(server, {"--watch", scene_, "--watch-after-step", "1"}, statuses);
    QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
    QVERIFY(!r.out.contains("scene_changed"));
    QVERIFY(r.out.contains("\"finished\""));
    QCOMPARE(server.stopsReceived(), 0);
    QCOMPARE(reports(statuses, "finished", ""), 1);
  }

  void a_change_seen_before_the_first_step_sends_nothing() {
    gw::test::RosbridgeTestServer server;
    QVERIFY(server.listen());
    std::vector<json> statuses;
    const Run r = executeOn(server, {"--watch", dir_ + "/moved.json", "--watch-after-step", "0"}, statuses);
    QVERIFY2(r.exitCode == 3, qPrintable(r.out + r.err));
    QVERIFY(r.out.contains("\"scene_changed\""));
    QVERIFY2(r.out.contains("nothing was sent"), qPrintable(r.out));
    QCOMPARE(server.count("publish", "/groundwork/plan"), 0);
    QCOMPARE(server.count("call_service", "/groundwork/start"), 0);
    QVERIFY(statuses.empty());
  }
};

GW_TEST_GUILESS_MAIN(ExecuteWatchRosbridgeCliTest)

}  // namespace execute_watch_rosbridge_cli_test

#include "execute_watch_rosbridge_cli_test.moc"
