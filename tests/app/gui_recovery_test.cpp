// The operator's session survives a crash: a real `groundwork gui` process opens the sample, runs
// the loop and autosaves its session; it is killed with SIGKILL, and the next `groundwork gui`
// finds the recovery file and restores the same task and plan (the workbench test checks that
// edits and marker moves are in that file and that a clean end removes it). Runs under Xvfb when a display is set (CI's xvfb-run), else Qt's offscreen platform.
#include "support/groundwork_process.h"
#include "support/test_main.h"

#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QProcess>
#include <QtTest>
#include <nlohmann/json.hpp>

#include <fstream>

namespace gui_recovery_test {

namespace {

using gw::test::readJson;
using gw::test::sourcePath;
using gw::test::tmpPath;

const char* kTask = "pick up the mug and place it at [0.4, 0.2, 0.1]";

QString dataHome() { return tmpPath("recovery_xdg_data"); }
// QStandardPaths::AppDataLocation of organisation "groundwork", application "groundwork".
QString recoveryFile() { return dataHome() + "/groundwork/groundwork/recovery/session.json"; }

void startGui(QProcess& p, const QStringList& args) {
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.insert("XDG_DATA_HOME", dataHome());
  env.insert("XDG_CONFIG_HOME", tmpPath("recovery_xdg_config"));
  if (!env.contains("DISPLAY") || env.value("DISPLAY").isEmpty()) env.insert("QT_QPA_PLATFORM", "offscreen");
  p.setProcessEnvironment(env);
  p.setProcessChannelMode(QProcess::SeparateChannels);
  p.start(QStringLiteral(GW_GROUNDWORK_BIN), QStringList{"gui"} + args);
}

// Waits until `done` holds, spinning the event loop; false after `ms`.
template <typename F>
bool waitFor(F done, int ms) {
  QElapsedTimer t;
  t.start();
  while (!done()) {
    if (t.elapsed() > ms) return false;
    QTest::qWait(100);
  }
  return true;
}

int planSteps(const nlohmann::json& doc) {
  if (!doc.is_object() || !doc.contains("plan") || !doc["plan"].is_object() || !doc["plan"].contains("task_steps"))
    return 0;
  return static_cast<int>(doc["plan"]["task_steps"].size());
}

}  // namespace

class GuiRecoveryTest : public QObject {
  Q_OBJECT

 private slots:
  void a_session_killed_with_sigkill_is_restored_at_the_next_start() {
    QDir(dataHome()).removeRecursively();
    QProcess first;
    startGui(first, {"--task", kTask, "--run", sourcePath("resources/samples/mug_scene.json")});
    QVERIFY2(first.waitForStarted(10000), qPrintable(first.errorString()));
    // The loop's plan is autosaved shortly after it lands in the draft.
    const bool saved = waitFor([] { return planSteps(readJson(recoveryFile())) > 0; }, 120000);
    QVERIFY2(saved, qPrintable(QString::fromLocal8Bit(first.readAllStandardError())));
    first.kill();  // SIGKILL: no destructor, no clean end
    QVERIFY(first.waitForFinished(10000));
    QCOMPARE(first.exitStatus(), QProcess::CrashExit);
    QVERIFY(QFile::exists(recoveryFile()));
    const nlohmann::json before = readJson(recoveryFile());
    // The sample names its own task, which the workbench takes over --task.
    const QString task = QString::fromStdString(before.value("task", std::string()));
    QVERIFY(!task.isEmpty());
    const int steps = planSteps(before);
    QVERIFY(before.contains("recovery") && before["recovery"]["approval_states"].size() == std::size_t(steps));

    QProcess second;
    startGui(second, {"--recover", "yes"});
    QVERIFY(second.waitForStarted(10000));
    QString err;
    const bool restored = waitFor(
        [&] {
          err += QString::fromLocal8Bit(second.readAllStandardError());
          return err.contains("restored the session saved in");
        },
        120000);
    QVERIFY2(restored, qPrintable(err));
    QVERIFY2(err.contains(QStringLiteral("task '%1', %2 plan step(s)").arg(task).arg(steps)), qPrintable(err));
    second.kill();
    QVERIFY(second.waitForFinished(10000));
  }
};

GW_TEST_GUILESS_MAIN(GuiRecoveryTest)

}  // namespace gui_recovery_test

#include "gui_recovery_test.moc"
