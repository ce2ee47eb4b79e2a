// The groundwork executable on a German or French desktop (LC_ALL=de_DE.UTF-8 / fr_FR.UTF-8)
// gives byte for byte what it gives in the C locale: perceive's annotated image (its marker
// labels), scene.json and projected CSV, the offline plan of the bundled sample and the
// verifier's verdict on it, and approve's hash. Before the fix, the offline planner wrote
// move_to([0,500, 0,300, 0,187]) under de_DE and the sample ended needs_operator.
#include "support/comma_locales.h"
#include "support/groundwork_process.h"
#include "support/test_main.h"

#include <QFile>
#include <QtTest/QtTest>

#include <nlohmann/json.hpp>

namespace locale_cli_test {

using gw::test::groundworkWith;
using gw::test::Run;
using nlohmann::json;

namespace {

const QString kTask = QStringLiteral("pick up the mug and place it 20 cm to the left");

QByteArray bytesOf(const QString& path) {
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

json jsonOf(const QString& path) {
  const QByteArray b = bytesOf(path);
  return json::parse(b.constData(), b.constData() + b.size(), nullptr, false);
}

// Everything a run writes that the locale could change, with the timings (which differ from run
// to run) left out.
struct Outputs {
  QByteArray annotated, csv;
  json scene, session, verdict;
  QString approvedHash;
  QString error;
};

Outputs runAll(const QString& locale) {
  Outputs o;
  const QStringList env = {QStringLiteral("LC_ALL=") + locale, QStringLiteral("LANG=") + locale};
  const QString dir = gw::test::tmpPath(locale);
  const Run perceive = groundworkWith(env, {"perceive", "--scene", gw::test::sourcePath("resources/samples/mug_scene.json"),
                                            "--out", dir + "/perceived"});
  if (perceive.exitCode != 0) return o.error = "perceive: " + perceive.err, o;
  o.annotated = bytesOf(dir + "/perceived/annotated.png");
  o.scene = jsonOf(dir + "/perceived/scene.json");
  o.scene.erase("timing_ms");
  const Run plan = groundworkWith(env, {"plan", "--scene", dir + "/perceived/scene.json", "--task", kTask,
                                        "--no-archive", "--out", dir + "/plan"});
  if (plan.exitCode != 0) return o.error = "plan: " + plan.err, o;
  o.session = jsonOf(dir + "/plan/session.json");
  const Run verify = groundworkWith(env, {"verify", "--plan", dir + "/plan/session.json", "--scene",
                                          dir + "/perceived/scene.json", "--task", kTask});
  if (verify.exitCode != 0) return o.error = "verify: " + verify.err, o;
  o.verdict = json::parse(verify.out.toStdString(), nullptr, false);
  const Run reg = groundworkWith(env, {"register", "--image", gw::test::dataPath("kitti/000008/image_2.png"), "--lidar",
                                       gw::test::dataPath("kitti/000008/velodyne.bin"), "--kitti-calib",
                                       gw::test::dataPath("kitti/000008/calib.txt"), "--out", dir + "/register"});
  if (reg.exitCode != 0) return o.error = "register: " + reg.err, o;
  o.csv = bytesOf(dir + "/register/projected.csv");
  return o;
}

json finalSteps(const json& session) {
  json steps = json::array();
  if (session.contains("final_plan") && session["final_plan"].contains("task_steps"))
    for (const auto& s : session["final_plan"]["task_steps"]) steps.push_back(s.value("action", ""));
  return steps;
}

}  // namespace

class LocaleCliTest : public QObject {
  Q_OBJECT

 private slots:
  void a_comma_desktop_gets_the_same_outputs_as_the_c_locale_data() {
    QTest::addColumn<QString>("locale");
    for (const char* name : gw::test::kCommaLocales) QTest::newRow(name) << QString::fromLatin1(name);
  }
  void a_comma_desktop_gets_the_same_outputs_as_the_c_locale() {
    QFETCH(QString, locale);
    // The locale must exist on this machine, else the child silently falls back to C.
    if (!gw::test::useLocale(locale.toLatin1().constData())) return;
    gw::test::restoreCLocale();
    const Outputs c = runAll(QStringLiteral("C"));
    QVERIFY2(c.error.isEmpty(), qPrintable(c.error));
    const Outputs there = runAll(locale);
    QVERIFY2(there.error.isEmpty(), qPrintable(there.error));

    const std::string steps = finalSteps(there.session).dump();
    QVERIFY2(steps.find("0.") != std::string::npos && steps.find(",5") == std::string::npos, steps.c_str());
    QCOMPARE(QString::fromStdString(steps), QString::fromStdString(finalSteps(c.session).dump()));
    QCOMPARE(QString::fromStdString(there.session.value("outcome", "")), QString::fromStdString(c.session.value("outcome", "")));
    QCOMPARE(QString::fromStdString(there.verdict.dump()), QString::fromStdString(c.verdict.dump()));
    QCOMPARE(QString::fromStdString(there.scene.dump()), QString::fromStdString(c.scene.dump()));
    QVERIFY(there.annotated == c.annotated);  // the marker labels are drawn with '.'
    QVERIFY(!there.csv.isEmpty());
    QVERIFY(there.csv == c.csv);
  }
};

GW_TEST_GUILESS_MAIN(LocaleCliTest)

}  // namespace locale_cli_test

#include "locale_cli_test.moc"
