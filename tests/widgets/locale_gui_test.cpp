// The workbench on a German desktop: the process starts with LC_ALL=de_DE.UTF-8, so
// QApplication adopts the German locale (C library and QLocale both write 0,5), exactly as the
// issue was reported. The sample task runs with the offline planner and must give the same plan
// texts, plan cells, verdict and the same annotated image the VLM sees as in the C locale, with
// '.' everywhere. This test does not pin the locale the way the groundwork executable does: it
// checks that the workbench's own code is locale-independent.
#include "plan/plan_table_model.h"
#include "support/gui_support.h"
#include "support/test_main.h"

#include <QApplication>
#include <QLocale>
#include <QtTest/QtTest>

#include <clocale>
#include <cstdlib>
#include <cstring>

namespace locale_gui_test {

using namespace gw;

namespace {

const QString kTask = QStringLiteral("pick up the mug and place it 20 cm to the left");

struct RunResult {
  QStringList actions, cells;
  QString outcome, readout;
  std::string image;
};

RunResult runSample() {
  RunResult r;
  ui::Workbench wb(test::testSettings());
  if (!test::openAndWait(wb, {test::sampleScene()})) return r;
  QSignalSpy finished(&wb.loop(), &ui::LoopFacet::loopFinished);
  if (!wb.loop().run(kTask) || !finished.wait(120000)) return r;
  for (std::size_t i = 0; i < wb.plan().draft().size(); ++i) r.actions << QString::fromStdString(wb.plan().draft().step(i).actionText);
  ui::PlanTableModel model(wb.plan());
  for (int row = 0; row < model.rowCount(); ++row)
    r.cells << model.data(model.index(row, ui::PlanTableModel::ParametersColumn)).toString();
  if (wb.loop().outcome()) r.outcome = QString::fromStdString(wb.loop().outcome()->outcome);
  const auto& log = wb.loop().dialogue().entries();
  if (!log.empty() && !log.front().images.empty()) r.image = log.front().images.front().bytes;
  const auto scene = wb.scene().current();
  if (scene && !scene->markers().empty() && scene->markers()[0].hasMarker()) {
    const cv::Point px = scene->markers()[0].marker().px;
    r.readout = QString::fromStdString(scene->readout(px.x, px.y).text());
  }
  return r;
}

}  // namespace

class LocaleGuiTest : public QObject {
  Q_OBJECT

 private slots:
  void the_german_desktop_plans_exactly_what_the_c_locale_plans() {
    // The test process was started under de_DE (see main): prove the locale is active.
    char probe[16];
    std::snprintf(probe, sizeof probe, "%.1f", 0.5);
    if (std::strcmp(probe, "0,5") != 0) GW_SKIP_OR_FAIL_UNDER_CI("de_DE.UTF-8 is not installed (locale-gen de_DE.UTF-8)");
    QCOMPARE(QLocale().decimalPoint(), QStringLiteral(","));
    const RunResult german = runSample();
    QVERIFY2(!german.actions.isEmpty(), "the loop gave no plan under de_DE");

    std::setlocale(LC_ALL, "C");
    QLocale::setDefault(QLocale::c());
    const RunResult c = runSample();
    QVERIFY(!c.actions.isEmpty());

    QCOMPARE(german.actions, c.actions);
    QCOMPARE(german.cells, c.cells);
    QCOMPARE(german.outcome, c.outcome);
    QCOMPARE(german.readout, c.readout);
    QVERIFY2(german.readout.contains(QStringLiteral("base [")), qPrintable(german.readout));
    QVERIFY(!german.image.empty());
    QVERIFY2(german.image == c.image, "the annotated image the VLM sees differs under de_DE");
    const QRegularExpression commaDecimal(QStringLiteral("\\d,\\d"));
    for (const QString& a : german.actions) QVERIFY2(!commaDecimal.match(a).hasMatch(), qPrintable(a));
    qInfo("outcome under de_DE and C: %s; first step %s", qPrintable(german.outcome), qPrintable(german.actions.front()));
  }
};

int testMain(int argc, char** argv) {
  if (!qEnvironmentVariableIsSet("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  qputenv("LC_ALL", "de_DE.UTF-8");  // QApplication adopts it: the desktop of the report
  QApplication app(argc, argv);
  LocaleGuiTest test;
  return QTest::qExec(&test, argc, argv);
}

GW_TEST_CUSTOM_MAIN(testMain)

}  // namespace locale_gui_test

#include "locale_gui_test.moc"
