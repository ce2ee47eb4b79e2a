// The parts the main window is composed of: the dock layout survives a restart, the shortcuts
// are all set, distinct and reach their actions from the keyboard, the status bar shows
// Ok / Warn / Error per component, and the settings dialog refuses what the settings refuse.
#include "common/status_board.h"
#include "frames/frames_panel.h"
#include "layout/dock_layout.h"
#include "plan/plan_editor.h"
#include "settings/settings_dialog.h"
#include "support/gui_support.h"
#include "support/test_main.h"
#include "taskbar/task_bar.h"

#include <QAction>
#include <QComboBox>
#include <QApplication>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QFile>
#include <QLabel>
#include <QLineEdit>
#include <QMainWindow>
#include <QMimeData>
#include <QSet>
#include <QSettings>
#include <QUrl>
#include <QtTest/QtTest>

namespace window_parts_gui_test {

using namespace gw;
using ui::Workbench;

namespace {

struct TwoDockWindow {
  QMainWindow window;
  QDockWidget* a;
  QDockWidget* b;
  TwoDockWindow() {
    a = new QDockWidget(QStringLiteral("A"), &window);
    a->setObjectName(QStringLiteral("dockA"));
    a->setWidget(new QLabel(QStringLiteral("a")));
    b = new QDockWidget(QStringLiteral("B"), &window);
    b->setObjectName(QStringLiteral("dockB"));
    b->setWidget(new QLabel(QStringLiteral("b")));
    window.addDockWidget(Qt::LeftDockWidgetArea, a);
    window.addDockWidget(Qt::RightDockWidgetArea, b);
    window.resize(800, 600);
  }
};

}  // namespace

class WindowPartsTest : public QObject {
  Q_OBJECT

 private slots:
  void the_dock_layout_survives_a_restart();
  void a_layout_saved_for_other_docks_is_ignored();
  void shortcuts_are_set_distinct_and_reach_their_actions();
  void the_status_bar_shows_each_component_with_its_reason();
  void the_settings_dialog_refuses_invalid_settings();
  void the_settings_dialog_edits_the_image_format_sent_to_the_vlm();
  void drops_of_local_files_only_are_accepted();
};

void WindowPartsTest::the_dock_layout_survives_a_restart() {
  const QString path = test::scratch(QStringLiteral("layout.ini"));
  QFile::remove(path);
  {
    TwoDockWindow w;
    w.window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w.window));
    w.window.addDockWidget(Qt::BottomDockWidgetArea, w.a);  // the operator moved A
    w.b->hide();                                            // and closed B
    QSettings store(path, QSettings::IniFormat);
    ui::saveWindowLayout(store, w.window, 3);
  }
  TwoDockWindow w;
  w.window.show();
  QVERIFY(QTest::qWaitForWindowExposed(&w.window));
  QCOMPARE(w.window.dockWidgetArea(w.a), Qt::LeftDockWidgetArea);
  QSettings store(path, QSettings::IniFormat);
  QVERIFY(ui::restoreWindowLayout(store, w.window, 3));
  QCOMPARE(w.window.dockWidgetArea(w.a), Qt::BottomDockWidgetArea);
  QVERIFY(w.b->isHidden());
}

void WindowPartsTest::a_layout_saved_for_other_docks_is_ignored() {
  const QString path = test::scratch(QStringLiteral("old_layout.ini"));
  QFile::remove(path);
  {
    TwoDockWindow w;
    w.window.addDockWidget(Qt::BottomDockWidgetArea, w.a);
    QSettings store(path, QSettings::IniFormat);
    ui::saveWindowLayout(store, w.window, 1);
  }
  TwoDockWindow w;
  QSettings store(path, QSettings::IniFormat);
  QVERIFY(!ui::restoreWindowLayout(store, w.window, 2));
  QCOMPARE(w.window.dockWidgetArea(w.a), Qt::LeftDockWidgetArea);
  QSettings empty(test::scratch(QStringLiteral("none.ini")), QSettings::IniFormat);
  QVERIFY(!ui::restoreWindowLayout(empty, w.window, 2));
}

void WindowPartsTest::shortcuts_are_set_distinct_and_reach_their_actions() {
  Workbench wb(test::testSettings());
  QWidget window;
  auto* task = new ui::TaskBar(wb.loop(), wb.plan(), wb.scene(), wb.input(), wb.statuses(), wb.settings(), &window);
  auto* plan = new ui::PlanEditor(wb.plan(), wb.loop(), wb.statuses(), &window);
  auto* frames = new ui::FramesPanel(wb.input(), wb.scene(), wb.loop(), wb.statuses(), &window);
  const QList<QAction*> actions = {task->runAction(),          task->cancelAction(),      task->stopAction(),
                                   plan->approveAction(),      plan->rejectAction(),      plan->approveAllAction(),
                                   plan->sendAction(),         plan->undoAction(),        plan->redoAction(),
                                   frames->openAction(),       frames->saveSessionAction()};
  QSet<QString> keys;
  for (QAction* a : actions) {
    QVERIFY2(!a->shortcut().isEmpty(), qPrintable(a->text()));
    for (const QKeySequence& k : a->shortcuts()) {
      QVERIFY2(!keys.contains(k.toString()), qPrintable(k.toString()));
      keys.insert(k.toString());
    }
  }
  QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
  QVERIFY(wb.editing().insertStep(0, QStringLiteral("move_to([0.5, 0.3, 0.3])")));
  QVERIFY(wb.editing().insertStep(1, QStringLiteral("release()")));
  window.show();
  QVERIFY(QTest::qWaitForWindowExposed(&window));
  window.activateWindow();
  QTest::keyClick(&window, Qt::Key_A, Qt::ControlModifier | Qt::ShiftModifier);  // approve all
  QCOMPARE(wb.plan().draft().state(0), document::StepState::Approved);
  QCOMPARE(wb.plan().draft().state(1), document::StepState::Approved);
  // Ctrl+Z undoes the last edit, not the approval (approving is no undo step): the plan as it was
  // before that edit, unapproved as it was then; Ctrl+Shift+Z redoes the edit and never approves
  // again (issue 23, row 13).
  QTest::keyClick(&window, Qt::Key_Z, Qt::ControlModifier);
  QCOMPARE(wb.plan().draft().size(), std::size_t(1));
  QCOMPARE(wb.plan().draft().state(0), document::StepState::Pending);
  QTest::keySequence(&window, plan->redoAction()->shortcut());  // Ctrl+Shift+Z or Ctrl+Y, as the platform has it
  QCOMPARE(wb.plan().draft().size(), std::size_t(2));
  QVERIFY(wb.plan().draft().state(0) != document::StepState::Approved);
  QVERIFY(wb.plan().draft().state(1) != document::StepState::Approved);
  QVERIFY(!plan->sendAction()->isEnabled());
  QVERIFY(wb.editing().approveAll());
  QTest::keyClick(&window, Qt::Key_F12);  // the stop key voids every approval
  QCOMPARE(wb.plan().draft().state(0), document::StepState::Stale);
  QVERIFY(wb.statuses().status(document::Component::Robot).reason.contains(QStringLiteral("stopped")));
}

void WindowPartsTest::the_status_bar_shows_each_component_with_its_reason() {
  Workbench wb(test::testSettings());
  ui::StatusBoard board([&wb](document::Component c) { return wb.statuses().status(c); });
  QObject::connect(&wb.statuses(), &ui::StatusFacet::statusChanged, &board, &ui::StatusBoard::showStatus);
  QVERIFY(board.text(document::Component::Sensor).startsWith(QStringLiteral("Sensor Warn: no input")));
  QVERIFY(board.text(document::Component::Model).startsWith(QStringLiteral("Model Ok: offline planner")));
  QVERIFY(!wb.input().open({test::scratch(QStringLiteral("missing.pcd"))}));
  QVERIFY(board.text(document::Component::Sensor).startsWith(QStringLiteral("Sensor Error: ")));
  QVERIFY(board.text(document::Component::Sensor).contains(QStringLiteral("no such file")));
  auto* label = board.findChild<QLabel*>(QStringLiteral("statusSensor"));
  QVERIFY(label);
  QVERIFY(label->text().contains(ui::healthColor(document::Health::Error).name()));
  QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
  QVERIFY(board.text(document::Component::Sensor).startsWith(QStringLiteral("Sensor Ok: ")));
  QVERIFY(label->text().contains(ui::healthColor(document::Health::Ok).name()));
}

void WindowPartsTest::the_settings_dialog_refuses_invalid_settings() {
  ui::WorkbenchSettings s = test::testSettings();
  ui::SettingsDialog dialog(s);
  QVERIFY(dialog.settings().validate());
  // The weights are a preset or four spin boxes now, so an invalid safe zone stands for what the
  // settings refuse: its minimum above its maximum.
  auto* lo = dialog.findChild<QDoubleSpinBox*>(QStringLiteral("safeMinx"));
  auto* hi = dialog.findChild<QDoubleSpinBox*>(QStringLiteral("safeMaxx"));
  QVERIFY(lo && hi);
  const double was = lo->value();
  lo->setValue(hi->value() + 0.5);
  QVERIFY(!dialog.settings().validate());
  dialog.accept();
  QCOMPARE(dialog.result(), int(QDialog::Rejected));  // still open: accept() refused
  const auto labels = dialog.findChildren<QLabel*>();
  bool named = false;
  for (QLabel* l : labels) named |= l->text().contains(QStringLiteral("safe zone"));
  QVERIFY2(named, "the refusal names the setting at fault");
  lo->setValue(was);
  auto* preset = dialog.findChild<QComboBox*>(QStringLiteral("weightsPreset"));
  QVERIFY(preset);
  preset->setCurrentIndex(preset->findText(QStringLiteral("precision")));
  dialog.accept();
  QCOMPARE(dialog.result(), int(QDialog::Accepted));
  QCOMPARE(QString::fromStdString(dialog.settings().weights), QStringLiteral("precision"));
}

void WindowPartsTest::the_settings_dialog_edits_the_image_format_sent_to_the_vlm() {
  ui::WorkbenchSettings s = test::testSettings();
  s.imageFormat = "jpeg";
  ui::SettingsDialog dialog(s);
  auto* format = dialog.findChild<QComboBox*>(QStringLiteral("imageFormat"));
  QVERIFY(format);
  QCOMPARE(format->currentText(), QStringLiteral("jpeg"));  // the setting as saved is shown
  QCOMPARE(format->count(), 2);
  format->setCurrentIndex(format->findText(QStringLiteral("png")));
  dialog.accept();
  QCOMPARE(dialog.result(), int(QDialog::Accepted));
  QCOMPARE(dialog.settings().imageFormat, std::string("png"));
  // Persisted with the other settings, under vlm/image_format.
  const QString file = test::scratch(QStringLiteral("image_format_settings.ini"));
  QFile::remove(file);
  {
    QSettings store(file, QSettings::IniFormat);
    QVERIFY(ui::saveSettings(store, dialog.settings()).ok());
  }
  QSettings store(file, QSettings::IniFormat);
  QCOMPARE(store.value(QStringLiteral("vlm/image_format")).toString(), QStringLiteral("png"));
  QCOMPARE(ui::loadSettings(store, test::testSettings()).imageFormat, std::string("png"));
}

void WindowPartsTest::drops_of_local_files_only_are_accepted() {
  QMimeData local;
  local.setUrls({QUrl::fromLocalFile(test::sampleScene())});
  QCOMPARE(ui::droppedPaths(&local), QStringList{test::sampleScene()});
  QMimeData remote;
  remote.setUrls({QUrl(QStringLiteral("https://example.org/scene.json"))});
  QVERIFY(ui::droppedPaths(&remote).isEmpty());
  QMimeData many;
  many.setUrls({QUrl::fromLocalFile(QStringLiteral("/a")), QUrl::fromLocalFile(QStringLiteral("/b")),
                QUrl::fromLocalFile(QStringLiteral("/c"))});
  QVERIFY(ui::droppedPaths(&many).isEmpty());
  QVERIFY(ui::droppedPaths(nullptr).isEmpty());
}

int testMain(int argc, char** argv) {
  if (!qEnvironmentVariableIsSet("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  WindowPartsTest test;
  return QTest::qExec(&test, argc, argv);
}

GW_TEST_CUSTOM_MAIN(testMain)

}  // namespace window_parts_gui_test

#include "window_parts_gui_test.moc"
