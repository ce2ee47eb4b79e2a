// Headless approval and execution as an operator scripts them: perceive the bundled sample, plan
// it offline, approve, execute on the simulated arm; and every way a plan must be refused (no
// approval, edited after approval, another scene, other verifier settings or another arm at
// execute time, an expired or already used approval, an unsigned or forged one where a signature
// is required, a verifier finding, an unreachable target) ends with a message, exit 1 and not
// one execution event. Every run uses its own key folder under the scratch folder, and the ledger
// of used approvals is the per-user one, here under the scratch folder's XDG_DATA_HOME: no
// command-line option names it (issue 23, row 1).
#include "support/groundwork_process.h"
#include "support/test_main.h"

#include <QDir>
#include <QtTest>
#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

namespace approve_execute_test {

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

QString scratchData() { return tmpPath("xdg_data"); }
QString scratchLedger() { return scratchData() + "/groundwork/approvals.sqlite"; }
QString scratchConfig() { return tmpPath("sample") + "/config"; }

// execute with the scratch key folder (the ledger is the user's: XDG_DATA_HOME is the scratch one).
Run execute(QStringList args) {
  return groundwork(QStringList{"execute"} + args + QStringList{"--config-dir", scratchConfig()});
}

}  // namespace

class ApproveExecuteTest : public QObject {
  Q_OBJECT

  QString dir_, scene_, plan_, approval_;

 private slots:
  void initTestCase() {
    QDir(scratchData()).removeRecursively();
    qputenv("XDG_DATA_HOME", scratchData().toUtf8());  // every groundwork run below inherits it
    qputenv("XDG_CONFIG_HOME", tmpPath("xdg_config").toUtf8());
    dir_ = tmpPath("sample");
    Run r = groundwork({"perceive", "--scene", gw::test::sourcePath("resources/samples/mug_scene.json"),
                        "--out", dir_});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    scene_ = dir_ + "/scene.json";
    r = groundwork({"plan", "--scene", scene_, "--image", dir_ + "/annotated.png", "--task", kTask,
                    "--backend", "offline", "--no-archive", "--out", dir_});
    QVERIFY2(r.exitCode == 0 && r.out.contains("\"accepted\""), qPrintable(r.out + r.err));
    plan_ = dir_ + "/session.json";
    QDir(scratchConfig()).removeRecursively();
    approval_ = approve("approval.json");
    QVERIFY(!approval_.isEmpty());
  }

  // A fresh approval of the sample plan (approvals are used once); "" when approve failed.
  QString approve(const QString& name, QStringList extra = {}) {
    const QString out = dir_ + "/" + name;
    QFile::remove(out);
    const Run r = groundwork(QStringList{"approve", "--plan", plan_, "--scene", scene_, "--task", kTask,
                                         "--operator", "alice", "--out", out, "--config-dir", scratchConfig()} +
                             extra);
    if (r.exitCode != 0) qWarning("%s", qPrintable(r.err));
    return r.exitCode == 0 ? out : QString();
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
    const Run r = execute({"--plan", plan_, "--approval", approval_, "--robot", "sim"});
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
    const Run r = execute({"--plan", edited, "--approval", approval_, "--robot", "sim"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("the plan changed after approval"), qPrintable(r.err));
    QVERIFY(events(r).empty());
  }

  void a_missing_or_forged_approval_is_refused() {
    Run r = execute({"--plan", plan_, "--approval", dir_ + "/none.json", "--robot", "sim"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY(events(r).empty());
    auto a = nlohmann::json::parse(readText(approval_));
    a["plan_sha256"] = std::string(64, '0');
    writeText(dir_ + "/forged.json", a.dump());
    r = execute({"--plan", plan_, "--approval", dir_ + "/forged.json", "--robot", "sim"});
    QCOMPARE(r.exitCode, 1);
    // Refused on the hash itself, whatever ran before (the approval may have been used already).
    QVERIFY2(r.err.contains("bound plan's content hash"), qPrintable(r.err));
    QVERIFY(events(r).empty());
    // A fresh approval forged the same way: still the hash, and the honest one is not used up.
    const QString fresh = approve("fresh_to_forge.json");
    auto b = nlohmann::json::parse(readText(fresh));
    b["plan_sha256"] = std::string(64, '0');
    writeText(dir_ + "/forged_fresh.json", b.dump());
    r = execute({"--plan", plan_, "--approval", dir_ + "/forged_fresh.json", "--robot", "sim"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("bound plan's content hash") && !r.err.contains("already used"), qPrintable(r.err));
    r = execute({"--plan", plan_, "--approval", fresh, "--robot", "sim"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  }

  void the_ledger_is_the_users_whatever_archive_is_named() {
    const QString once = approve("ledger.json");
    Run r = execute({"--plan", plan_, "--approval", once, "--robot", "sim"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY(QFile::exists(scratchLedger()));
    // No option names another ledger: --archive is gone from execute (exit 2, nothing runs) ...
    r = execute({"--plan", plan_, "--approval", once, "--robot", "sim", "--archive", dir_ + "/b.sqlite"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY(events(r).empty());
    // ... and a second run is refused, naming the user's ledger.
    r = execute({"--plan", plan_, "--approval", once, "--robot", "sim"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("was already used") && r.err.contains(scratchLedger()), qPrintable(r.err));
    QVERIFY(events(r).empty());
  }

  void another_cloud_beside_the_approved_scene_is_refused() {
    // A copy of the perceived folder: the same scene.json, byte for byte, beside another cloud.
    const QString copy = dir_ + "/cloud_copy";
    QDir(copy).removeRecursively();
    QDir().mkpath(copy);
    QVERIFY(QFile::copy(scene_, copy + "/scene.json"));
    QVERIFY(QFile::copy(dir_ + "/cloud_base.pcd", copy + "/cloud_base.pcd"));
    const QString out = copy + "/approval.json";
    Run r = groundwork({"approve", "--plan", plan_, "--scene", copy + "/scene.json", "--task", kTask, "--operator",
                        "alice", "--out", out, "--config-dir", scratchConfig()});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto a = nlohmann::json::parse(readText(out));
    QCOMPARE(QString::fromStdString(a["cloud_sha256"].get<std::string>()).size(), 64);
    // Another valid cloud, one point far from every path: only its hash tells it apart.
    writeText(copy + "/cloud_base.pcd",
              "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
              "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n-0.9 -0.9 0\n");
    r = execute({"--plan", plan_, "--approval", out, "--robot", "sim"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("is not the cloud approval"), qPrintable(r.err));
    QVERIFY(events(r).empty());
  }

  void a_fractional_validity_is_refused_not_cut() {
    const QString out = dir_ + "/fraction.json";
    QFile::remove(out);
    const Run r = groundwork({"approve", "--plan", plan_, "--scene", scene_, "--task", kTask, "--operator", "alice",
                              "--out", out, "--valid-for", "1.9", "--config-dir", scratchConfig()});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("whole seconds"), qPrintable(r.err));
    QVERIFY(!QFile::exists(out));
  }

  void another_scene_than_the_approved_one_is_refused() {
    std::string scene = readText(scene_);
    const QString other = dir_ + "/other_scene.json";
    writeText(other, scene + " ");
    const Run r = execute({"--plan", plan_, "--approval", approval_, "--scene", other,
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
    const Run r = execute({"--plan", plan_, "--approval", approve("fault.json"), "--robot", "sim",
                              "--faults", dir_ + "/faults.json"});
    QCOMPARE(r.exitCode, 1);
    const auto e = events(r);
    QVERIFY(!e.empty());
    QCOMPARE(e.back()["event"].get<std::string>(), std::string("step_failed"));
    QCOMPARE(e.back()["step_id"].get<std::string>(), std::string("3"));
  }

  void an_unreachable_rosbridge_server_ends_in_a_stated_stop() {
    const Run r = execute({"--plan", plan_, "--approval", approve("rosbridge.json"), "--robot",
                              "rosbridge", "--url", "ws://127.0.0.1:1", "--timeout", "2"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("no end of execution"), qPrintable(r.err));
    QVERIFY(events(r).empty());
  }

  void an_approval_runs_once_and_a_replay_is_refused() {
    const QString once = approve("once.json");
    Run r = execute({"--plan", plan_, "--approval", once, "--robot", "sim"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    r = execute({"--plan", plan_, "--approval", once, "--robot", "sim"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("was already used") && r.err.contains("runs once"), qPrintable(r.err));
    QVERIFY(events(r).empty());
  }

  void the_approval_binds_canonical_texts_targets_settings_arm_and_expiry() {
    const auto a = nlohmann::json::parse(readText(approve("bound.json")));
    QCOMPARE(a["version"].get<int>(), 2);
    QCOMPARE(a["bound_steps"].size(), std::size_t(8));
    for (const auto& step : a["bound_steps"]) {
      QVERIFY(step["canonical"].is_string() && step["action"].is_string() && step["step_id"].is_string());
      if (step["canonical"].get<std::string>().rfind("move_to(", 0) == 0) QVERIFY(step["target"].is_array());
    }
    QCOMPARE(a["arm"].get<std::string>(), std::string("panda"));
    QCOMPARE(a["settings_sha256"].get<std::string>().size(), std::size_t(64));
    QVERIFY(a["expires_at"].get<std::string>() > a["approved_at"].get<std::string>());
    QVERIFY(!a.contains("signature"));  // no key in the scratch folder
  }

  void settings_or_arm_other_than_the_approved_ones_are_refused_data() {
    QTest::addColumn<QStringList>("extra");
    QTest::addColumn<QString>("expected");
    QTest::newRow("another home") << QStringList{"--home", "0.3,0.0,0.4"} << "verifier settings";
    QTest::newRow("a settings file") << QStringList{"--settings", tmpPath("sample") + "/looser.json"}
                                     << "verifier settings";
    QTest::newRow("no arm") << QStringList{"--arm", "none"} << "is not the arm";
    QTest::newRow("the Panda as URDF") << QStringList{"--arm", gw::test::sourcePath("resources/robots/panda.urdf"),
                                                      "--base-link", "panda_link0", "--tip-link", "panda_hand"}
                                       << "is not the arm";
  }
  void settings_or_arm_other_than_the_approved_ones_are_refused() {
    QFETCH(QStringList, extra);
    QFETCH(QString, expected);
    writeText(dir_ + "/looser.json", R"({"max_force": 20})");
    const Run r = execute(QStringList{"--plan", plan_, "--approval", approve("other.json"), "--robot", "sim"} + extra);
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("refused") && r.err.contains(expected), qPrintable(r.err));
    QVERIFY(events(r).empty());
  }

  void an_expired_approval_is_refused() {
    const QString path = approve("expired.json");
    auto a = nlohmann::json::parse(readText(path));
    a["approved_at"] = "2020-01-01T00:00:00Z";
    a["expires_at"] = "2020-01-01T00:10:00Z";
    writeText(path, a.dump(2));
    const Run r = execute({"--plan", plan_, "--approval", path, "--robot", "sim"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("expired at 2020-01-01T00:10:00Z"), qPrintable(r.err));
    QVERIFY(events(r).empty());
  }

  void a_plan_that_reads_differently_than_approved_is_refused() {
    // The text is unchanged (same source hash) but the approval claims other canonical texts, as
    // when another build or locale parsed the same text differently.
    const QString path = approve("reads.json");
    auto a = nlohmann::json::parse(readText(path));
    a["bound_steps"][0]["canonical"] = "move_to([0, 0, 0])";
    writeText(path, a.dump(2));
    const Run r = execute({"--plan", plan_, "--approval", path, "--robot", "sim"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("reads differently") && r.err.contains("step 1"), qPrintable(r.err));
    QVERIFY(events(r).empty());
  }

  void signed_approvals_run_where_a_signature_is_required_and_forgeries_do_not() {
    Run r = groundwork({"operator", "init", "--name", "alice", "--config-dir", scratchConfig()});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY(QFile::exists(scratchConfig() + "/operators/alice.pub"));
    QCOMPARE(int(QFile(scratchConfig() + "/operator/ed25519.pem").permissions() &
                 (QFileDevice::ReadGroup | QFileDevice::ReadOther)),
             0);
    const QString signedPath = approve("signed.json");
    const auto a = nlohmann::json::parse(readText(signedPath));
    QVERIFY(a.contains("signature"));
    r = execute({"--plan", plan_, "--approval", signedPath, "--robot", "sim", "--require-signature"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));

    // Unsigned, where a signature is required.
    const QString unsignedPath = approve("unsigned.json", {"--no-sign"});
    r = execute({"--plan", plan_, "--approval", unsignedPath, "--robot", "sim", "--require-signature"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("is not signed"), qPrintable(r.err));

    // A forgery: a fresh approval id and a later expiry with every hash left correct, and the
    // signature of the real approval copied over.
    auto forged = nlohmann::json::parse(readText(approve("to_forge.json", {"--no-sign"})));
    forged["signature"] = a["signature"];
    writeText(dir_ + "/forged_signed.json", forged.dump(2));
    r = execute({"--plan", plan_, "--approval", dir_ + "/forged_signed.json", "--robot", "sim",
                 "--require-signature"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("does not match its contents"), qPrintable(r.err));
    QVERIFY(events(r).empty());

    // Once a key exists, an unsigned approval is refused without --allow-unsigned (row 9) ...
    r = execute({"--plan", plan_, "--approval", approve("unsigned2.json", {"--no-sign"}), "--robot", "sim"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("is not signed, and operators' keys exist") && r.err.contains("--allow-unsigned"),
             qPrintable(r.err));
    r = execute({"--plan", plan_, "--approval", approve("unsigned3.json", {"--no-sign"}), "--robot", "sim",
                 "--allow-unsigned"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    // ... and so is a signed one whose signature was removed or whose expiry was edited.
    auto stripped = nlohmann::json::parse(readText(approve("to_strip.json")));
    QVERIFY(stripped.contains("signature"));
    stripped.erase("signature");
    writeText(dir_ + "/stripped.json", stripped.dump(2));
    r = execute({"--plan", plan_, "--approval", dir_ + "/stripped.json", "--robot", "sim"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("is not signed"), qPrintable(r.err));
    auto later = nlohmann::json::parse(readText(approve("to_extend.json")));
    later["expires_at"] = "2099-01-01T00:00:00Z";
    writeText(dir_ + "/extended.json", later.dump(2));
    r = execute({"--plan", plan_, "--approval", dir_ + "/extended.json", "--robot", "sim"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("does not match its contents"), qPrintable(r.err));
    QVERIFY(events(r).empty());

    // A key signs only for its own operator: bob's key cannot approve for alice (row 10).
    const QString bobConfig = dir_ + "/bob";
    QDir(bobConfig).removeRecursively();
    QCOMPARE(groundwork({"operator", "init", "--name", "bob", "--config-dir", bobConfig}).exitCode, 0);
    QVERIFY(QFile::copy(bobConfig + "/operators/bob.pub", scratchConfig() + "/operators/bob.pub"));
    const QString byBob = dir_ + "/bob_for_alice.json";
    QFile::remove(byBob);
    r = groundwork({"approve", "--plan", plan_, "--scene", scene_, "--task", kTask, "--operator", "alice",
                    "--out", byBob, "--config-dir", bobConfig});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("is bob's, not alice's"), qPrintable(r.err));
    QVERIFY(!QFile::exists(byBob));
    // bob approving as bob is fine, and runs where bob's key is trusted.
    r = groundwork({"approve", "--plan", plan_, "--scene", scene_, "--task", kTask, "--operator", "bob",
                    "--out", byBob, "--config-dir", bobConfig});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    r = execute({"--plan", plan_, "--approval", byBob, "--robot", "sim", "--require-signature"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    // Renamed to alice after signing: the signature no longer matches.
    r = groundwork({"approve", "--plan", plan_, "--scene", scene_, "--task", kTask, "--operator", "bob",
                    "--out", byBob, "--config-dir", bobConfig});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    auto renamed = nlohmann::json::parse(readText(byBob));
    renamed["operator"] = "alice";
    writeText(byBob, renamed.dump(2));
    r = execute({"--plan", plan_, "--approval", byBob, "--robot", "sim"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("does not match its contents"), qPrintable(r.err));

    // Signed by a key that is not among the trusted ones.
    const QString otherConfig = dir_ + "/mallory";
    QDir(otherConfig).removeRecursively();
    QCOMPARE(groundwork({"operator", "init", "--name", "mallory", "--config-dir", otherConfig}).exitCode, 0);
    const QString byMallory = dir_ + "/mallory.json";
    r = groundwork({"approve", "--plan", plan_, "--scene", scene_, "--task", kTask, "--operator", "mallory",
                    "--out", byMallory, "--config-dir", otherConfig});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    r = execute({"--plan", plan_, "--approval", byMallory, "--robot", "sim", "--require-signature"});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("not among the trusted"), qPrintable(r.err));
    QDir(scratchConfig()).removeRecursively();  // later approvals stay unsigned
  }

  void a_plan_file_nested_100000_deep_is_refused_with_a_message() {
    const QString path = dir_ + "/deep_plan.json";
    writeText(path, "{\"task_steps\": " + std::string(100000, '[') + std::string(100000, ']') + "}");
    const Run r = groundwork({"approve", "--plan", path, "--scene", scene_, "--operator", "bob", "--out",
                              dir_ + "/deep_approval.json", "--config-dir", scratchConfig()});
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("nested more than"), qPrintable(r.err));
  }

  void huge_or_infinite_timeouts_are_refused_before_anything_is_sent_data() {
    QTest::addColumn<QString>("timeout");
    QTest::newRow("1e7") << "1e7";
    QTest::newRow("inf") << "inf";
    QTest::newRow("nan") << "nan";
    QTest::newRow("negative") << "-1";
  }
  void huge_or_infinite_timeouts_are_refused_before_anything_is_sent() {
    QFETCH(QString, timeout);
    const QString path = approve("timeout.json");
    Run r = execute({"--plan", plan_, "--approval", path, "--robot", "rosbridge", "--url",
                     "ws://127.0.0.1:1", "--timeout", timeout});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("--timeout"), qPrintable(r.err));
    // The approval was not used up by the refused call.
    r = execute({"--plan", plan_, "--approval", path, "--robot", "sim"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  }

  void bad_usage_exits_2() {
    QCOMPARE(execute({"--plan", plan_, "--approval", approval_}).exitCode, 2);
    QCOMPARE(execute({"--plan", plan_, "--approval", approval_, "--robot", "ur5"}).exitCode, 2);
    QCOMPARE(groundwork({"approve", "--plan", plan_, "--scene", scene_}).exitCode, 2);
  }
};

GW_TEST_GUILESS_MAIN(ApproveExecuteTest)

}  // namespace approve_execute_test

#include "approve_execute_test.moc"
