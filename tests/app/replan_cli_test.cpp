// `groundwork replan` and `execute --from-step` as a scripted run uses them, on generated cells
// (worldgen --change) at seeds no other test uses: the cell perceived, planned offline; the
// changed cell perceived; the plan re-planned after step K on it. A moved headphone (the target)
// is grasped within 3 cm of its new true grasp point and diff.json lists the changed steps; the
// re-plan is approved with --from-step K+1 and runs to its end from step K+1. A bystander moved
// far from every path leaves the plan unchanged. A stand moved after the grasp is re-planned from
// the held state (no new grasp) and runs. Bad input: K out of range, a session without a plan, a
// missing session, a --from-step that is not the re-plan's, a missing approval on rosbridge.
#include "support/groundwork_process.h"
#include "support/test_main.h"

#include <QDir>
#include <QFile>
#include <QtTest>
#include <nlohmann/json.hpp>

#include <Eigen/Core>

#include <cstdio>
#include <fstream>

namespace replan_cli_test {

namespace {

using gw::test::groundwork;
using gw::test::readJson;
using gw::test::Run;
using gw::test::tmpPath;
using nlohmann::json;

bool moveTarget(const std::string& action, Eigen::Vector3d& p) {
  double x = 0, y = 0, z = 0;
  if (std::sscanf(action.c_str(), "move_to([%lf, %lf, %lf])", &x, &y, &z) != 3) return false;
  p = {x, y, z};
  return true;
}

// Where the plan's first grasp after `from` closes: the target of the move before it.
bool graspAt(const json& plan, std::size_t from, Eigen::Vector3d& at) {
  const json& steps = plan["task_steps"];
  for (std::size_t i = from; i < steps.size(); ++i) {
    if (steps[i]["action"].get<std::string>().rfind("grasp(", 0) != 0) continue;
    for (std::size_t j = i; j-- > 0;)
      if (moveTarget(steps[j]["action"].get<std::string>(), at)) return true;
  }
  return false;
}

double nearestGraspPoint(const json& truth, const std::string& name, const Eigen::Vector3d& at) {
  double best = 1e9;
  for (const auto& o : truth["objects"]) {
    if (o["name"] != name) continue;
    for (const auto& g : o["grasp_points"]) best = std::min(best, (Eigen::Vector3d(g[0], g[1], g[2]) - at).norm());
  }
  return best;
}

std::vector<std::string> idsOf(const json& list) {
  std::vector<std::string> out;
  for (const auto& v : list) out.push_back(v.is_string() ? v.get<std::string>() : v.dump());
  return out;
}

}  // namespace

class ReplanCliTest : public QObject {
  Q_OBJECT

  QString config_;

  // worldgen --change, both views perceived, the first planned offline. Returns the cell folder.
  QString cell(const char* seed, const std::string& object, QString& task) {
    const QString dir = tmpPath(QString("cell_%1_%2").arg(seed, QString::fromStdString(object)));
    QDir(dir).removeRecursively();
    Run r = groundwork({"worldgen", "--task", "1", "--seed", seed, "--change",
                        QString::fromStdString(object) + ":0.04,0.03", "--out", dir});
    if (r.exitCode != 0) return qWarning("%s", qPrintable(r.err)), QString();
    task = QString::fromStdString(readJson(dir + "/scene.json")["task"].get<std::string>());
    for (const QString& view : {QString("p"), QString("cp")}) {
      const QString input = view == "p" ? dir + "/scene.json" : dir + "/changed/scene.json";
      r = groundwork({"perceive", "--scene", input, "--out", dir + "/" + view});
      if (r.exitCode != 0) return qWarning("%s", qPrintable(r.err)), QString();
    }
    r = groundwork({"plan", "--scene", dir + "/p/scene.json", "--image", dir + "/p/annotated.png", "--task", task,
                    "--backend", "offline", "--no-archive", "--out", dir + "/p"});
    if (r.exitCode != 0 || readJson(dir + "/p/session.json")["outcome"] != "accepted")
      return qWarning("%s", qPrintable(r.out + r.err)), QString();
    return dir;
  }

  Run replan(const QString& dir, int k) {
    return groundwork({"replan", "--session", dir + "/p", "--scene", dir + "/cp/scene.json", "--image",
                       dir + "/cp/annotated.png", "--after-step", QString::number(k), "--backend", "offline",
                       "--no-archive", "--out", dir + "/r"});
  }

  // approve --from-step K+1 and execute --from-step K+1 on the new scene.
  Run approveAndExecute(const QString& dir, const QString& task, int k) {
    const QString from = QString::number(k + 1);
    Run r = groundwork({"approve", "--plan", dir + "/r/plan.json", "--scene", dir + "/cp/scene.json", "--task", task,
                        "--operator", "alice", "--from-step", from, "--out", dir + "/r/approval.json",
                        "--config-dir", config_});
    if (r.exitCode != 0) return r;
    return groundwork({"execute", "--plan", dir + "/r/plan.json", "--approval", dir + "/r/approval.json", "--robot",
                       "sim", "--from-step", from, "--config-dir", config_});
  }

  static int firstStepStarted(const QString& out) {
    for (const QString& line : out.split('\n', Qt::SkipEmptyParts)) {
      const json j = json::parse(line.toStdString(), nullptr, false);
      if (j.is_object() && j.value("event", "") == "step_started") return j["step"].get<int>();
    }
    return -1;
  }

  // The distractor farthest from every motion of the cell's reference plan, and how far it lies.
  static std::pair<std::string, double> farBystander(const QString& dir) {
    const json truth = readJson(dir + "/truth.json");
    std::vector<Eigen::Vector3d> path;
    for (const auto& step : truth["reference_plan"]["task_steps"]) {
      Eigen::Vector3d p;
      if (moveTarget(step["action"].get<std::string>(), p)) path.push_back(p);
    }
    std::string name;
    double farthest = 0;
    for (const auto& o : truth["objects"]) {
      const std::string n = o["name"];
      if (n == "headphone" || n == "stand") continue;
      Eigen::Vector3d lo, hi;
      for (int a = 0; a < 3; ++a) lo[a] = o["extent"]["min"][a], hi[a] = o["extent"]["max"][a];
      double nearest = 1e9;
      for (std::size_t k = 0; k + 1 < path.size(); ++k)
        for (int s = 0; s <= 100; ++s) {
          const Eigen::Vector3d q = path[k] + (path[k + 1] - path[k]) * (s / 100.0);
          nearest = std::min(nearest, (q.cwiseMax(lo).cwiseMin(hi) - q).norm());
        }
      if (nearest > farthest) farthest = nearest, name = n;
    }
    return {name, farthest};
  }

 private slots:
  void initTestCase() {
    QDir(tmpPath("xdg_data")).removeRecursively();
    qputenv("XDG_DATA_HOME", tmpPath("xdg_data").toUtf8());
    qputenv("XDG_CONFIG_HOME", tmpPath("xdg_config").toUtf8());
    config_ = tmpPath("config");
  }

  void a_moved_headphone_is_grasped_where_it_now_is_and_the_run_goes_on() {
    for (const char* seed : {"3131", "5757"}) {
      QString task;
      const QString dir = cell(seed, "headphone", task);
      QVERIFY(!dir.isEmpty());
      const int k = 1;  // above the headphone where it was
      Run r = replan(dir, k);
      QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
      const json summary = json::parse(r.out.toStdString(), nullptr, false);
      QCOMPARE(summary["outcome"].get<std::string>(), std::string("accepted"));
      const json old = readJson(dir + "/p/session.json")["final_plan"];
      const json plan = readJson(dir + "/r/plan.json");
      const json diff = readJson(dir + "/r/diff.json");
      QCOMPARE(plan["task_steps"][0], old["task_steps"][0]);  // the executed prefix, unchanged
      QCOMPARE(plan["executed_prefix"]["executed"].get<int>(), k);
      QVERIFY(plan["executed_prefix"]["held"].is_null());
      // The grasp follows the headphone: within 3 cm of its new true grasp point.
      Eigen::Vector3d at;
      QVERIFY(graspAt(plan, k, at));
      const json truth = readJson(dir + "/changed/truth.json");
      const double d = nearestGraspPoint(truth, "headphone", at);
      Eigen::Vector3d before;
      QVERIFY(graspAt(old, 0, before));
      const double stale = nearestGraspPoint(truth, "headphone", before);
      std::printf("FIGURE seed %s: re-planned grasp %.4f m from the moved headphone's true grasp point "
                  "(the old plan's grasp %.4f m)\n", seed, d, stale);
      QVERIFY2(d < 0.03, qPrintable(QString("seed %1: %2 m").arg(seed).arg(d)));
      QVERIFY(stale > 0.03);
      // diff.json lists the changed steps: the moves down to the grasp, at least.
      for (const char* key : {"unchanged", "changed", "added", "removed"}) QVERIFY(diff.contains(key));
      const auto changed = idsOf(diff["changed"]);
      QVERIFY2(!changed.empty(), qPrintable(QString::fromStdString(diff.dump())));
      QVERIFY(std::find(changed.begin(), changed.end(), "2") != changed.end());
      QVERIFY(idsOf(diff["unchanged"]).front() == "1");
      // Approved for the rest and run from step K+1 on the simulated arm.
      r = approveAndExecute(dir, task, k);
      QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
      QVERIFY(r.out.contains("\"finished\""));
      QCOMPARE(firstStepStarted(r.out), k + 1);
      QVERIFY2(r.out.contains("from step 2"), qPrintable(r.out));
    }
  }

  void a_far_bystander_leaves_the_plan_unchanged() {
    for (const char* seed : {"3131", "5757"}) {
      QString task;
      const QString base = tmpPath(QString("cell_%1_headphone").arg(seed));
      auto [name, farthest] = farBystander(base);
      if (name.empty() || farthest < 0.2) continue;  // no distractor far enough off the path
      const QString dir = cell(seed, name, task);
      QVERIFY(!dir.isEmpty());
      const Run r = replan(dir, 2);
      QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
      const json diff = readJson(dir + "/r/diff.json");
      QVERIFY2(diff["changed"].empty() && diff["added"].empty() && diff["removed"].empty(),
               qPrintable(QString("seed %1, %2 moved: %3").arg(seed, QString::fromStdString(name),
                                                               QString::fromStdString(diff.dump()))));
      QCOMPARE(diff["unchanged"].size(), readJson(dir + "/p/session.json")["final_plan"]["task_steps"].size());
      std::printf("FIGURE seed %s: %s moved 5 cm (%.2f m from every path): plan unchanged\n", seed, name.c_str(), farthest);
    }
  }

  void a_moved_stand_after_the_grasp_is_reached_from_the_held_state() {
    QString task;
    const QString dir = cell("3131", "stand", task);
    QVERIFY(!dir.isEmpty());
    const json old = readJson(dir + "/p/session.json")["final_plan"];
    int k = -1;
    for (std::size_t i = 0; i < old["task_steps"].size(); ++i)
      if (old["task_steps"][i]["action"].get<std::string>().rfind("grasp(", 0) == 0) k = static_cast<int>(i) + 2;
    QVERIFY(k > 0);  // the lift after the grasp has run: the headphone is held
    Run r = replan(dir, k);
    QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
    const json plan = readJson(dir + "/r/plan.json");
    QCOMPARE(plan["executed_prefix"]["held"].get<std::string>(), std::string("headphone"));
    for (std::size_t i = static_cast<std::size_t>(k); i < plan["task_steps"].size(); ++i)
      QVERIFY(plan["task_steps"][i]["action"].get<std::string>().rfind("grasp(", 0) != 0);
    QVERIFY(!readJson(dir + "/r/diff.json")["changed"].empty());
    r = approveAndExecute(dir, task, k);
    QVERIFY2(r.exitCode == 0, qPrintable(r.out + r.err));
    QCOMPARE(firstStepStarted(r.out), k + 1);
  }

  void bad_input_is_refused_with_its_reason() {
    const QString dir = tmpPath("cell_3131_headphone");
    QVERIFY(QFile::exists(dir + "/r/plan.json"));
    const int n = static_cast<int>(readJson(dir + "/p/session.json")["final_plan"]["task_steps"].size());
    Run r = replan(dir, n);
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("K must be 0 to " + QString::number(n - 1)), qPrintable(r.err));
    r = groundwork({"replan", "--session", dir + "/p", "--scene", dir + "/cp/scene.json", "--after-step", "-1",
                    "--out", dir + "/bad"});
    QCOMPARE(r.exitCode, 2);
    r = groundwork({"replan", "--session", dir + "/none", "--scene", dir + "/cp/scene.json", "--after-step", "1",
                    "--out", dir + "/bad"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains(dir + "/none/session.json"), qPrintable(r.err));
    const QString empty = tmpPath("no_plan");
    QDir().mkpath(empty);
    {
      std::ofstream(empty.toStdString() + "/session.json")
          << json{{"outcome", "needs_operator"}, {"reason", "the model failed"}, {"final_plan", nullptr},
                  {"task", "x"}, {"scene", "x.json"}}.dump();
    }
    r = groundwork({"replan", "--session", empty, "--scene", dir + "/cp/scene.json", "--after-step", "1", "--out",
                    dir + "/bad"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("has no plan") && r.err.contains("needs_operator"), qPrintable(r.err));
    // The re-plan continues after step 1: approval from another step is refused, naming it.
    r = groundwork({"approve", "--plan", dir + "/r/plan.json", "--scene", dir + "/cp/scene.json", "--operator", "alice",
                    "--from-step", "3", "--out", dir + "/bad.json", "--config-dir", config_});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("re-planned after step 1") && r.err.contains("from step 2"), qPrintable(r.err));
    // An executed prefix edited after the re-plan is refused.
    json edited = readJson(dir + "/r/plan.json");
    edited["task_steps"][0]["action"] = "move_to([0.3, 0.3, 0.3])";
    std::ofstream((dir + "/edited.json").toStdString()) << edited.dump(2);
    r = groundwork({"approve", "--plan", dir + "/edited.json", "--scene", dir + "/cp/scene.json", "--operator", "alice",
                    "--from-step", "2", "--out", dir + "/bad.json", "--config-dir", config_});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("not the executed steps"), qPrintable(r.err));
    // An approval of the whole plan does not run from a later step (the state is bound).
    r = groundwork({"approve", "--plan", dir + "/p/session.json", "--scene", dir + "/p/scene.json", "--operator",
                    "alice", "--out", dir + "/whole.json", "--config-dir", config_});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    r = groundwork({"execute", "--plan", dir + "/p/session.json", "--approval", dir + "/whole.json", "--robot", "sim",
                    "--from-step", "3", "--config-dir", config_});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("verifier settings"), qPrintable(r.err));
    // rosbridge takes --from-step too (execute_from_step_rosbridge_cli_test); a missing approval is refused.
    r = groundwork({"execute", "--plan", dir + "/r/plan.json", "--approval", dir + "/none.json", "--robot",
                    "rosbridge", "--from-step", "2"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("no valid approval"), qPrintable(r.err));
  }
};

GW_TEST_APPLESS_MAIN(ReplanCliTest)

}  // namespace replan_cli_test

#include "replan_cli_test.moc"
