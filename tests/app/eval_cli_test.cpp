// `groundwork eval` as a user runs it: two shards merged with `eval merge DIR... --out DIR` give
// the unsharded run's table.md, the supervisor options are taken as `plan` takes them, and a
// broken trial file in a resumed folder ends with a message naming it, not a crash.
#include "support/groundwork_process.h"
#include "support/test_main.h"

#include <QtTest>

#include <filesystem>
#include <fstream>

namespace eval_cli_test {

namespace {

using gw::test::groundwork;
using gw::test::Run;
QString tmp(const QString& name) {
  const QString dir = gw::test::tmpPath(name);
  std::filesystem::remove_all(dir.toStdString());
  return dir;
}

std::string slurp(const QString& path) {
  std::ifstream in(path.toStdString());
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

const QStringList kCampaign = {"eval", "--tasks", "1,2", "--trials", "2", "--systems", "grounded,no-slm", "--seed", "11",
                               "--paper", ""};

}  // namespace

class EvalCliTest : public QObject {
  Q_OBJECT

 private slots:
  void two_shards_merged_give_the_unsharded_table() {
    const QString whole = tmp("whole"), a = tmp("shard1"), b = tmp("shard2"), merged = tmp("merged");
    Run r = groundwork(kCampaign + QStringList{"--out", whole}, 300000);
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY2(r.err.contains("wall time (physics included)"), qPrintable(r.err));
    r = groundwork(kCampaign + QStringList{"--shard", "1/2", "--out", a}, 300000);
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    r = groundwork(kCampaign + QStringList{"--shard", "2/2", "--out", b}, 300000);
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    r = groundwork({"eval", "merge", a, b, "--out", merged, "--paper", ""});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err + r.out));
    const std::string table = slurp(merged + "/table.md");
    QVERIFY(table.find("TSR is task success in the true cell: a SIMULATION") != std::string::npos);
    QCOMPARE(table, slurp(whole + "/table.md"));
    QVERIFY(QFile::exists(merged + "/sessions/task2_seed12_no-slm/session.json"));
    QCOMPARE(groundwork({"eval", "merge", "--out", tmp("none")}).exitCode, 2);  // no folders named
  }

  void eval_takes_the_supervisor_options_of_plan() {
    const Run r = groundwork({"eval", "--help"});
    QCOMPARE(r.exitCode, 0);
    for (const char* option : {"--supervisor-backend", "--supervisor-base-url", "--supervisor-model", "--supervisor-replay",
                               "--masks"})
      QVERIFY2(r.out.contains(option), option);
    const Run offline = groundwork({"eval", "--supervisor-backend", "offline", "--out", tmp("sup")});
    QCOMPARE(offline.exitCode, 2);
    QVERIFY2(offline.err.contains("cannot supervise"), qPrintable(offline.err));
  }

  void a_broken_trial_file_in_a_resumed_folder_is_named() {
    const QString out = tmp("broken");
    std::filesystem::create_directories((out + "/trials").toStdString());
    std::ofstream((out + "/trials/task1_seed11_grounded.json").toStdString()) << R"({"task": "one"})";
    const Run r = groundwork({"eval", "--tasks", "1", "--seed", "11", "--out", out, "--paper", ""}, 300000);
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains("task1_seed11_grounded.json") && r.err.contains("not a trial record"), qPrintable(r.err));
    const Run merge = groundwork({"eval", "merge", out, "--out", tmp("broken_merged"), "--paper", ""});
    QCOMPARE(merge.exitCode, 1);
    QVERIFY2(merge.err.contains("not a trial record"), qPrintable(merge.err));
  }
};

GW_TEST_GUILESS_MAIN(EvalCliTest)

}  // namespace eval_cli_test

#include "eval_cli_test.moc"
