// `cmake --install` gives a relocatable tree that works on its own (docs/install.md): installed
// into a fresh prefix, the installed groundwork perceives the installed sample and verifies the
// installed sample plan from an empty folder, with no ../shared beside it, and nothing it writes
// or prints names the source tree or ../shared (the data comes from P/share/groundwork, found
// from the executable). The tree holds the three executables, the data, the desktop entry, the
// icon and the man page.
#include "support/groundwork_process.h"
#include "support/test_main.h"

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QProcess>
#include <QTemporaryDir>
#include <QtTest/QtTest>

#include <nlohmann/json.hpp>

namespace install_tree_test {

using nlohmann::json;

namespace {

struct Ran {
  int code = -1;
  QString out, err;
};

Ran run(const QString& program, const QStringList& args, const QString& folder, int timeoutMs = 120000) {
  QProcess p;
  p.setWorkingDirectory(folder);
  p.start(program, args);
  if (!p.waitForFinished(timeoutMs)) p.kill();
  p.waitForFinished(5000);
  return {p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1, QString::fromLocal8Bit(p.readAllStandardOutput()),
          QString::fromLocal8Bit(p.readAllStandardError())};
}

QString textOf(const QString& path) {
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? QString::fromUtf8(f.readAll()) : QString();
}

// What a run must not name: this source tree, or the shared data beside it.
QString sourceMention(const QString& text) {
  const QString source = QDir(QStringLiteral(GW_SOURCE_DIR)).canonicalPath();
  if (text.contains(source)) return source;
  if (text.contains(QStringLiteral("shared/data"))) return QStringLiteral("shared/data");
  return {};
}

}  // namespace

class InstallTreeTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    QVERIFY(prefix_.isValid());
    QVERIFY(work_.isValid());
    const Ran r = run(QStringLiteral(GW_CMAKE_COMMAND),
                      {"--install", QStringLiteral(GW_BUILD_DIR), "--prefix", prefix_.path()}, work_.path(), 300000);
    QVERIFY2(r.code == 0, qPrintable(r.out.right(2000) + r.err.right(2000)));
  }

  void treeHoldsWhatIsInstalled() {
    for (const char* f : {"bin/groundwork", "bin/groundwork-headless", "bin/groundwork-gui", "bin/groundwork-bench-peers",
                          "share/groundwork/prompts/direct.prompt", "share/groundwork/prompts/vlm_direct.schema.json",
                          "share/groundwork/samples/mug_scene.json", "share/groundwork/samples/mug_plan.json",
                          "share/groundwork/samples/data/pcd/table_scene_mug_stereo_textured.pcd",
                          "share/groundwork/samples/data/redwood_livingroom/color/00000.jpg",
                          "share/groundwork/robots/panda.urdf", "share/groundwork/settings/defaults.json",
                          "share/applications/groundwork.desktop", "share/icons/hicolor/scalable/apps/groundwork.svg",
                          "share/man/man1/groundwork.1", "lib/groundwork/libgw_image_codecs.so",
                          "lib/groundwork/libgw_rosbag.so", "lib/groundwork/libgw_dnn.so", "lib/groundwork/libgw_curl.so"})
      QVERIFY2(QFileInfo::exists(prefix_.filePath(f)), f);
    QVERIFY2(textOf(prefix_.filePath("share/applications/groundwork.desktop")).contains("Exec=groundwork gui"), "desktop entry");
    // The installed scene names its frame under samples/data, not ../shared.
    QVERIFY(sourceMention(textOf(prefix_.filePath("share/groundwork/samples/mug_scene.json"))).isEmpty());
    // No RPATH into the build machine: the executables are found and linked the same anywhere.
    for (const char* exe : {"bin/groundwork", "bin/groundwork-headless"}) {
      const Ran elf = run(QStringLiteral("readelf"), {"-d", prefix_.filePath(exe)}, work_.path());
      QVERIFY2(elf.code == 0, qPrintable(elf.err));
      QVERIFY2(!elf.out.contains("RPATH") && !elf.out.contains("RUNPATH"), qPrintable(elf.out));
    }
  }

  // From an empty folder: no ../shared, no source tree around.
  void installedCommandsRunFromAnEmptyFolder() {
    const QString exe = prefix_.filePath("bin/groundwork");
    const QString samples = prefix_.filePath("share/groundwork/samples");
    QVERIFY(!QFileInfo::exists(work_.filePath("../shared")));
    const Ran perceive = run(exe, {"perceive", "--scene", samples + "/mug_scene.json", "--out", "mug"}, work_.path());
    QVERIFY2(perceive.code == 0, qPrintable(perceive.err));
    const QString scene = textOf(work_.filePath("mug/scene.json"));
    QVERIFY2(scene.contains(prefix_.path()), qPrintable(scene.left(400)));  // its source: the installed frame
    QVERIFY2(sourceMention(scene + perceive.out + perceive.err).isEmpty(), qPrintable(sourceMention(scene)));

    const Ran verify = run(exe, {"verify", "--plan", samples + "/mug_plan.json", "--scene", "mug/scene.json", "--task",
                                 "pick up the mug and place it 20 cm to the left"},
                           work_.path());
    QVERIFY2(verify.code == 0, qPrintable(verify.err));
    const json verdict = json::parse(verify.out.toStdString(), nullptr, false);
    QVERIFY2(verdict.is_object() && verdict.value("executability", 0.0) == 1.0, qPrintable(verify.out.left(800)));
    QVERIFY2(sourceMention(verify.out + verify.err).isEmpty(), qPrintable(verify.err));

    // The prompts come from the installed tree: a plan with the offline planner builds its prompt.
    const Ran plan = run(exe, {"plan", "--scene", "mug/scene.json", "--task", "pick up the mug", "--no-archive", "--out", "plan"},
                         work_.path());
    QVERIFY2(plan.code == 0, qPrintable(plan.err));
    QVERIFY2(sourceMention(textOf(work_.filePath("plan/session.json")) + plan.err).isEmpty(), qPrintable(plan.err));
  }

  // bench's default frame is the installed sample's, whatever the current folder.
  void benchDefaultsToTheInstalledSample() {
    const Ran bench = run(prefix_.filePath("bin/groundwork"), {"bench", "perceive", "--repeats", "1", "--out", "bench.json"},
                          work_.path());
    QVERIFY2(bench.code == 0, qPrintable(bench.err));
    QVERIFY2(sourceMention(bench.out + bench.err).isEmpty(), qPrintable(bench.err));
  }

 private:
  QTemporaryDir prefix_{QDir::tempPath() + QStringLiteral("/gw-install-XXXXXX")};
  QTemporaryDir work_{QDir::tempPath() + QStringLiteral("/gw-empty-XXXXXX")};
};

GW_TEST_GUILESS_MAIN(InstallTreeTest)

}  // namespace install_tree_test

#include "install_tree_test.moc"
