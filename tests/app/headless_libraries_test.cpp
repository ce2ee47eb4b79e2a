// The headless commands load no VTK, no Open3D and no QtWidgets (docs/install.md, "The
// executables"), and only what they use (docs/architecture.md, "Start-up"): the dynamic loader's
// own record of what a run loaded (LD_DEBUG=libs) is read for perceive, verify, plan, worldgen and
// bench perceive. None of them loads rosbag_storage, OpenCV's dnn, protobuf, libpython or libcurl
// (modules loaded with the first bag, network or HTTP request, core/modules.h; the plan here uses
// the offline planner); verify and perceive load no imgcodecs
// (PNG files are read and written by core/png_codec.h; the module comes with the first JPEG).
// `groundwork --help` is printed by the front, which loads the C library and nothing else. As a
// check that the record is read right, the same record of `groundwork gui --help` (handed to
// groundwork-gui) must name QtWidgets and VTK, a perceive of the sample bag must name the bag
// module and rosbag_storage, and every headless record must name QtCore... or the test would pass
// on empty output. A structural check, not a timing: nothing here depends on the machine's load.
#include "support/groundwork_process.h"
#include "support/test_main.h"

#include <QRegularExpression>
#include <QSet>
#include <QtTest/QtTest>

namespace headless_libraries_test {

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

// What a command loads only when it reads a bag or runs a network (core/modules.h).
QStringList onDemandOnly(const QSet<QString>& libs) {
  QStringList bad;
  static const QRegularExpression heavy(
      QStringLiteral("^lib(gw_rosbag|rosbag_storage|gw_dnn|opencv_dnn|protobuf|python3|gw_curl|curl|gnutls|ldap|ssh2|rtmp)"));
  for (const QString& l : libs)
    if (heavy.match(l).hasMatch()) bad << l;
  bad.sort();
  return bad;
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
    const QStringList bad = forbidden(libs) + onDemandOnly(libs);
    QVERIFY2(bad.isEmpty(), qPrintable(QStringLiteral("loaded ") + bad.join(QStringLiteral(", "))));
    // OpenCV's imgcodecs (and Debian's GDAL chain under it) comes only with the first image of a
    // format other than PNG (core/image_codecs.h): verify reads no image, perceive of the sample
    // writes three PNGs.
    const QString command = args.first();
    if (command == QLatin1String("verify") || command == QLatin1String("perceive")) {
      QVERIFY2(!libs.contains(QStringLiteral("libgw_image_codecs.so")) &&
                   !libs.contains(QStringLiteral("libopencv_imgcodecs.so.406")) && !libs.contains(QStringLiteral("libgdal.so.32")),
               "loaded imgcodecs for PNG files or none");
    }
  }

  // The front prints the command list itself: nothing but the C library is loaded.
  void helpLoadsOnlyTheCLibrary() {
    const Run r = traced({"--help"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err.right(2000)));
    QVERIFY2(r.out.contains(QStringLiteral("verify")) && r.out.contains(QStringLiteral("perceive")), qPrintable(r.out));
    QSet<QString> libs = loadedLibraries(r.err);
    QVERIFY2(libs.contains(QStringLiteral("libc.so.6")), "the loader's record names no libc: not read right");
    libs.remove(QStringLiteral("libc.so.6"));
    libs.remove(QStringLiteral("ld-linux-x86-64.so.2"));
    QVERIFY2(libs.isEmpty(), qPrintable(QStringLiteral("--help loaded ") + QStringList(libs.values()).join(QStringLiteral(", "))));
  }

  // The modules do come when used: a perceive of the sample bag loads rosbag_storage through
  // libgw_rosbag.so.
  void bagLoadsTheBagModule() {
    const Run r = traced({"perceive", "--bag", gw::test::sourcePath("resources/samples/redwood_livingroom.bag"), "--out",
                          gw::test::tmpPath("bag")});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err.right(2000)));
    const QSet<QString> libs = loadedLibraries(r.err);
    QVERIFY2(libs.contains(QStringLiteral("libgw_rosbag.so")) && libs.contains(QStringLiteral("librosbag_storage.so.4d")),
             "read a bag without the bag module?");
    QVERIFY2(!libs.contains(QStringLiteral("libopencv_dnn.so.406")), "loaded OpenCV's dnn for a bag");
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

GW_TEST_GUILESS_MAIN(HeadlessLibrariesTest)

}  // namespace headless_libraries_test

#include "headless_libraries_test.moc"
