// The headless commands load no VTK, no Open3D and no QtWidgets (docs/install.md, "The
// executables"): the dynamic loader's own record of what a run loaded (LD_DEBUG=libs) is read for
// --help, perceive, verify, plan, worldgen and bench perceive; --help and verify also load no
// imgcodecs (loaded with the first image, core/image_codecs.h). As a check that the record is read
// right, the same record of `groundwork gui --help` (handed to groundwork-gui) must name
// QtWidgets and VTK, and every record must name QtCore... or the test would pass on empty output.
// A structural check, not a timing: nothing here depends on the machine's load.
#include "support/groundwork_process.h"

#include <QRegularExpression>
#include <QSet>
#include <QtTest/QtTest>

using gw::test::groundworkWith;
using gw::test::Run;

namespace {

// The libraries the loader was asked for or initialised, by file name ("libvtkCommonCore-9.1.so.1"),
// from the lines LD_DEBUG=libs writes: "  12345:	find library=libfoo.so.1 [0]; searching" (a
// library needed by another), "  12345:	file=/path/libfoo.so [0];  dynamically loaded by ..." (dlopen)
// and "  12345:	calling init: /usr/lib/.../libfoo.so.1".
QSet<QString> loadedLibraries(const QString& loaderLog) {
  QSet<QString> out;
  static const QRegularExpression line(QStringLiteral("(?:calling init: |find library=|\\tfile=)(\\S+)"));
  for (auto it = line.globalMatch(loaderLog); it.hasNext();) {
    const QString path = it.next().captured(1);
    out.insert(path.mid(path.lastIndexOf(QLatin1Char('/')) + 1));
  }
  return out;
}

QStringList forbidden(const QSet<QString>& libs) {
  QStringList bad;
  static const QRegularExpression heavy(QStringLiteral("^lib(vtk|open3d|Qt6Widgets|Qt6OpenGLWidgets|pcl_io|pcl_visualization)"),
                                        QRegularExpression::CaseInsensitiveOption);
  for (const QString& l : libs)
    if (heavy.match(l).hasMatch()) bad << l;
  bad.sort();
  return bad;
}

Run traced(const QStringList& args) {
  return groundworkWith({QStringLiteral("LD_DEBUG=libs"), QStringLiteral("QT_QPA_PLATFORM=offscreen")}, args);
}

}  // namespace

class HeadlessLibrariesTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    perceived_ = gw::test::tmpPath(QStringLiteral("perceived"));
    const Run r = groundworkWith({}, {"perceive", "--scene", gw::test::sourcePath("resources/samples/mug_scene.json"),
                                      "--out", perceived_});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  }

  void headlessCommandLoadsNoGuiLibrary_data() {
    QTest::addColumn<QStringList>("args");
    const QString scene = gw::test::sourcePath("resources/samples/mug_scene.json");
    const QString plan = gw::test::sourcePath("resources/samples/mug_plan.json");
    QTest::newRow("help") << QStringList{"--help"};
    QTest::newRow("perceive") << QStringList{"perceive", "--scene", scene, "--out", gw::test::tmpPath("again")};
    QTest::newRow("verify") << QStringList{"verify", "--plan", plan, "--scene", perceived_ + "/scene.json"};
    QTest::newRow("plan") << QStringList{"plan", "--scene", perceived_ + "/scene.json", "--task", "pick up the mug",
                                         "--no-archive", "--out", gw::test::tmpPath("plan")};
    QTest::newRow("worldgen") << QStringList{"worldgen", "--task", "1", "--seed", "3", "--out", gw::test::tmpPath("cell")};
    QTest::newRow("bench perceive") << QStringList{"bench", "perceive", "--repeats", "1", "--out",
                                                   gw::test::tmpPath("bench.json")};
  }

  void headlessCommandLoadsNoGuiLibrary() {
    QFETCH(QStringList, args);
    const Run r = traced(args);
    QVERIFY2(r.exitCode == 0, qPrintable(r.err.right(2000)));
    const QSet<QString> libs = loadedLibraries(r.err);
    QVERIFY2(libs.contains(QStringLiteral("libQt6Core.so.6")), "the loader's record names no QtCore: not read right");
    const QStringList bad = forbidden(libs);
    QVERIFY2(bad.isEmpty(), qPrintable(QStringLiteral("loaded ") + bad.join(QStringLiteral(", "))));
    // OpenCV's imgcodecs (and Debian's GDAL chain under it) comes only with the first image read
    // or written (core/image_codecs.h): --help and verify touch none.
    const QString command = args.first();
    if (command == QLatin1String("--help") || command == QLatin1String("verify")) {
      QVERIFY2(!libs.contains(QStringLiteral("libopencv_imgcodecs.so.406")) && !libs.contains(QStringLiteral("libgdal.so.32")),
               "loaded imgcodecs without reading or writing an image");
    } else if (command == QLatin1String("perceive")) {
      QVERIFY2(libs.contains(QStringLiteral("libgw_image_codecs.so")), "perceive wrote its images without the image module?");
    }
  }

  // The record does show the GUI libraries where they are used: the workbench is handed to
  // groundwork-gui, which loads them.
  void guiCommandLoadsTheWidgetsAndVtk() {
    const Run r = traced({"gui", "--help"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err.right(2000)));
    const QStringList bad = forbidden(loadedLibraries(r.err));
    QVERIFY2(bad.contains(QStringLiteral("libQt6Widgets.so.6")), qPrintable(bad.join(QStringLiteral(", "))));
    QVERIFY2(bad.filter(QRegularExpression(QStringLiteral("^libvtk"))).size() > 0, qPrintable(bad.join(QStringLiteral(", "))));
  }

 private:
  QString perceived_;
};

QTEST_GUILESS_MAIN(HeadlessLibrariesTest)
#include "headless_libraries_test.moc"
