// `groundwork execute --robot sim --watch SCENE --watch-after-step K`, as a scripted run uses it:
// the mug sample perceived, planned offline and approved; then a newer view of the cell taken
// after step K. The mug moved 5 cm: a scene_changed event names it and the steps it affects, the
// arm stops before step K+1 (no later step starts) and the run exits 3. The same view unchanged,
// or with a new object far from every path, lets the run finish. A view that cannot be read stops
// the run. On generated cells (worldgen --change) at unseen seeds, the moved target stops the run
// and a bystander far from every motion does not. --watch without its step, or the step without
// --watch, is a usage error (--robot rosbridge: execute_watch_rosbridge_cli_test).
#include "support/changed_cells.h"
#include "support/groundwork_process.h"
#include "support/test_main.h"

#include <QDir>
#include <QFile>
#include <QtTest>
#include <nlohmann/json.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cstdio>
#include <fstream>

namespace execute_watch_cli_test {

namespace {

using gw::test::groundwork;
using gw::test::readJson;
using gw::test::Run;
using gw::test::tmpPath;
using gw::test::writeJson;
using nlohmann::json;

const char* kTask = "pick up the mug and place it at [0.4, 0.2, 0.1]";

}  // namespace

class ExecuteWatchCliTest : public QObject {
  Q_OBJECT

  QString dir_, scene_, plan_;

  QString approve() { return gw::test::approveAsAlice(plan_, scene_, kTask, dir_ + "/config"); }
  Run execute(const QStringList& extra) {
    const QString approval = approve();
    if (approval.isEmpty()) return Run{};
    return groundwork(QStringList{"execute", "--plan", plan_, "--approval", approval, "--robot", "sim",
                                  "--config-dir", dir_ + "/config"} +
                      extra);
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
    json withBox = scene;
    json box = scene["objects"][0];
    box["name"] = "box";
    box["label"] = 99;
    for (int a = 0; a < 3; ++a) {  // a metre behind the robot's base, far from every path
      const double shift = a == 0 ? -1.2 : 0.0;
      box["marker_base"][a] = box["marker_base"][a].get<double>() + shift;
      box["extent_base"]["min"][a] = box["extent_base"]["min"][a].get<double>() + shift;
      box["extent_base"]["max"][a] = box["extent_base"]["max"][a].get<double>() + shift;
      for (auto& c : box["candidates"]) c["base"][a] = c["base"][a].get<double>() + shift;
    }
    withBox["objects"].push_back(box);
    writeJson(dir_ + "/with_box.json", withBox);
  }

  void a_moved_target_stops_the_arm_before_its_next_step() {
    const Run r = execute({"--watch", dir_ + "/moved.json", "--watch-after-step", "1"});
    QVERIFY2(r.exitCode == 3, qPrintable(r.out + r.err));
    const auto lines = gw::test::jsonLines(r.out);
    int changed = -1, stopped = -1, started = 0;
    for (size_t k = 0; k < lines.size(); ++k) {
      const std::string e = lines[k].value("event", "");
      if (e == "scene_changed") changed = static_cast<int>(k);
      if (e == "stopped") stopped = static_cast<int>(k);
      if (e == "step_started") ++started;
    }
    QVERIFY2(changed >= 0 && stopped > changed, qPrintable(r.out));
    const json& c = lines[static_cast<size_t>(changed)];
    QCOMPARE(c["moved"].size(), size_t(1));
    QCOMPARE(c["moved"][0]["name"].get<std::string>(), std::string("mug"));
    QVERIFY(std::abs(c["moved"][0]["by_m"].get<double>() - 0.05) < 1e-3);
    QVERIFY(!c["affected_steps"].empty());
    QCOMPARE(c["new_obstacles"].get<int>(), 0);
    QCOMPARE(started, 1);  // step 1 ran; step 2 never started
    QCOMPARE(lines[static_cast<size_t>(stopped)]["step"].get<int>(), 2);
    QVERIFY(r.err.contains("mug moved 5.0 cm"));
  }

  void an_unchanged_view_or_a_far_new_object_lets_the_run_finish() {
    for (const QString& view : {scene_, dir_ + "/with_box.json"}) {
      const Run r = execute({"--watch", view, "--watch-after-step", "2"});
      QVERIFY2(r.exitCode == 0, qPrintable(view + ": " + r.out + r.err));
      QVERIFY(!r.out.contains("scene_changed"));
      QVERIFY(r.out.contains("\"finished\""));
    }
  }

  void a_view_that_cannot_be_read_stops_the_run() {
    const QString broken = dir_ + "/broken.json";
    QFile f(broken);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write("{\"objects\": [");
    f.close();
    const Run r = execute({"--watch", broken, "--watch-after-step", "1"});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.out.contains("cannot be read"), qPrintable(r.out));
  }

  // Generated cells (worldgen --change) at seeds no other test uses: the headphone, the plan's
  // target, moved 5 cm stops the run before step 2; a distractor that lies far from every motion
  // of the reference plan, moved 5 cm, lets it finish.
  void generated_cells_stop_for_a_moved_target_and_not_for_a_far_bystander() {
    for (const char* seed : {"4242", "9191"}) {
      const QString cell = tmpPath(QString("cell_%1").arg(seed));
      Run r = groundwork({"worldgen", "--task", "1", "--seed", seed, "--out", cell});
      QVERIFY2(r.exitCode == 0, qPrintable(r.err));
      const json truth = readJson(cell + "/truth.json");
      // The distractor farthest from the reference plan's path.
      const auto [bystander, farthest] = gw::test::farBystander(truth);
      QVERIFY(gw::test::referencePath(truth).size() >= 2);
      for (const auto& [object, stops] : {std::pair<std::string, bool>{"headphone", true}, {bystander, false}}) {
        if (object.empty() || (!stops && farthest < 0.2)) continue;  // no distractor far enough off the path
        const QString dir = tmpPath(QString("cell_%1_%2").arg(seed, QString::fromStdString(object)));
        r = groundwork({"worldgen", "--task", "1", "--seed", seed, "--change", QString::fromStdString(object) + ":0.04,0.03",
                        "--out", dir});
        QVERIFY2(r.exitCode == 0, qPrintable(r.err));
        const QString task = QString::fromStdString(readJson(dir + "/scene.json")["task"].get<std::string>());
        r = groundwork({"perceive", "--scene", dir + "/scene.json", "--out", dir + "/p"});
        QVERIFY2(r.exitCode == 0, qPrintable(r.err));
        r = groundwork({"plan", "--scene", dir + "/p/scene.json", "--image", dir + "/p/annotated.png", "--task", task,
                        "--backend", "offline", "--no-archive", "--out", dir + "/p"});
        QVERIFY2(r.exitCode == 0, qPrintable(r.err));
        const QString approval = dir + "/approval.json";
        r = groundwork({"approve", "--plan", dir + "/p/session.json", "--scene", dir + "/p/scene.json", "--task", task,
                        "--operator", "alice", "--out", approval, "--config-dir", dir_ + "/config"});
        QVERIFY2(r.exitCode == 0, qPrintable(r.err));
        r = groundwork({"execute", "--plan", dir + "/p/session.json", "--approval", approval, "--robot", "sim",
                        "--config-dir", dir_ + "/config", "--watch", dir + "/changed/scene.json", "--watch-after-step", "1"});
        const QString what = QString("seed %1, %2 moved 5 cm: ").arg(seed, QString::fromStdString(object));
        if (stops) {
          QVERIFY2(r.exitCode == 3, qPrintable(what + r.out + r.err));
          QVERIFY2(r.out.contains("\"scene_changed\"") && r.out.contains("\"headphone\""), qPrintable(what + r.out));
          QVERIFY2(!r.out.contains("\"step\":2,\"step_id\":\"2\"}") || r.out.contains("stopped before step 2"), qPrintable(r.out));
        } else {
          QVERIFY2(r.exitCode == 0, qPrintable(what + r.out + r.err));
          QVERIFY2(r.err.contains(QString::fromStdString("watch: " + object + " moved")), qPrintable(what + r.err));
        }
      }
    }
  }

  void watch_options_are_checked_before_the_approval_is_used() {
    Run r = groundwork({"execute", "--plan", plan_, "--approval", dir_ + "/none.json", "--robot", "sim", "--watch", scene_});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("--watch-after-step"), qPrintable(r.err));
    r = groundwork({"execute", "--plan", plan_, "--approval", dir_ + "/none.json", "--robot", "rosbridge",
                    "--watch-after-step", "1"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("go together"), qPrintable(r.err));
    r = groundwork({"execute", "--plan", plan_, "--approval", dir_ + "/none.json", "--robot", "sim", "--watch", scene_,
                    "--watch-after-step", "x"});
    QCOMPARE(r.exitCode, 2);
  }
};

GW_TEST_APPLESS_MAIN(ExecuteWatchCliTest)

}  // namespace execute_watch_cli_test

#include "execute_watch_cli_test.moc"
