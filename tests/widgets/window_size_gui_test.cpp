// The main window (app/window, compiled into this test as the executable composes it) at a
// 1366x768 laptop screen: the window fits, and every toolbar's widgets and actions show whole,
// none pushed into the toolbar's overflow menu. The shot is kept as
// tmp/window_size_gui_test/window_1366x768.png for a look.
#include "window/main_window.h"

#include "support/gui_support.h"
#include "support/test_main.h"

#include <QAction>
#include <QDockWidget>
#include <QApplication>
#include <QScreen>
#include <QToolBar>
#include <QToolButton>
#include <QtTest/QtTest>

namespace window_size_gui_test {

using namespace gw;

class WindowSizeTest : public QObject {
  Q_OBJECT

 private:
  // The overflow button hidden, every action's widget shown whole inside the window, and every
  // control of a widget the bar holds (the task bar's fields and buttons) too, none squeezed.
  static void checkBar(QWidget& window, const QRect& inside, QToolBar* bar, const QString& where, int& checked) {
    if (!bar->isVisible()) return;
    ++checked;
    const QString name = QStringLiteral("the toolbar %1 in %2 (%3 px wide)").arg(bar->objectName(), where).arg(bar->width());
    for (auto* b : bar->findChildren<QToolButton*>(QStringLiteral("qt_toolbar_ext_button")))
      QVERIFY2(!b->isVisible(), qPrintable(name + QStringLiteral(" puts items in its overflow menu")));
    for (QAction* a : bar->actions()) {
      if (!a->isVisible()) continue;
      QWidget* w = bar->widgetForAction(a);
      QVERIFY2(w && w->isVisible(), qPrintable(name + QStringLiteral(": ") + a->text()));
      const QRect r(w->mapTo(&window, QPoint(0, 0)), w->size());
      QVERIFY2(inside.contains(r), qPrintable(name + QStringLiteral(": ") + a->text() + QStringLiteral(" lies outside the window")));
      for (QWidget* child : w->findChildren<QWidget*>(Qt::FindDirectChildrenOnly)) {
        if (child->isWindow() || !child->isVisibleTo(w)) continue;
        const QRect c(child->mapTo(&window, QPoint(0, 0)), child->size());
        QVERIFY2(child->isVisible() && inside.contains(c) && r.contains(c),
                 qPrintable(QStringLiteral("%1: %2 (%3) at %4,%5 %6x%7 is cut off")
                                .arg(name, QString::fromLatin1(child->metaObject()->className()), child->objectName())
                                .arg(c.x()).arg(c.y()).arg(c.width()).arg(c.height())));
        QVERIFY2(child->width() >= child->minimumSizeHint().width(),
                 qPrintable(QStringLiteral("%1: %2 is squeezed below its minimum width").arg(name, child->objectName())));
      }
    }
  }

 private slots:
  void the_whole_toolbar_shows_at_1366x768() {
    test::testSettings();  // the test's own data and config folders
    app::MainWindow window(false);
    window.resize(1366, 768);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QApplication::processEvents();
    qInfo("window %dx%d, its minimum %dx%d", window.width(), window.height(), window.minimumSizeHint().width(),
          window.minimumSizeHint().height());
    QVERIFY(window.width() <= 1366);
    QVERIFY(window.height() <= 768);
    QVERIFY(window.grab().save(test::scratch(QStringLiteral("window_1366x768_empty.png"))));
    // With the sample open and the loop run, as the operator works: the plan fills its table,
    // the dialogue its cards, the image its layers.
    QVERIFY(test::openAndWait(window.workbench(), {test::sampleScene()}));
    QVERIFY(window.workbench().loop().run(QStringLiteral("pick up the mug and place it 20 cm to the left")));
    QVERIFY(window.workbench().waitUntilIdle(120000));
    QApplication::processEvents();
    QVERIFY(window.width() <= 1366);
    QVERIFY(window.grab().save(test::scratch(QStringLiteral("window_1366x768.png"))));
    // Each dock in turn on top of its tab group, and its toolbars as the operator then sees them.
    const QRect inside = window.rect();
    int checked = 0;
    for (QDockWidget* dock : window.findChildren<QDockWidget*>()) {
      dock->raise();
      QApplication::processEvents();
      QVERIFY2(dock->isVisible(), qPrintable(dock->windowTitle()));
      for (QToolBar* bar : dock->findChildren<QToolBar*>()) checkBar(window, inside, bar, dock->windowTitle(), checked);
    }
    for (QToolBar* bar : window.findChildren<QToolBar*>(Qt::FindDirectChildrenOnly))
      checkBar(window, inside, bar, QStringLiteral("the main window"), checked);
    QVERIFY(checked >= 3);
    QVERIFY(window.grab().save(test::scratch(QStringLiteral("window_1366x768_last_dock.png"))));
  }
};

int testMain(int argc, char** argv) {
  if (!qEnvironmentVariableIsSet("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  WindowSizeTest test;
  return QTest::qExec(&test, argc, argv);
}

GW_TEST_CUSTOM_MAIN(testMain)

}  // namespace window_size_gui_test

#include "window_size_gui_test.moc"
