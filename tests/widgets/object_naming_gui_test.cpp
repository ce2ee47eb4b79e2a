// The operator names an object on the image and in the 3D view (double click or context menu on
// its marker, then the name dialog): the name and the fragile flag reach the scene, the verifier's
// scene, the prompt and the archive; Undo and Redo on the plan editor's stack restore and reapply
// it; bad names are refused and leave the scene as it was.
#include "archive/archive.h"
#include "image/image_panel.h"
#include "image/object_name_dialog.h"
#include "plan/plan_editor.h"
#include "scene3d/scene_view.h"
#include "support/gui_support.h"
#include "support/test_main.h"

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QFile>
#include <QLineEdit>
#include <QUndoStack>
#include <QtTest/QtTest>

namespace object_naming_gui_test {

using namespace gw;
using gw::ui::Workbench;

namespace {

// Answers the name dialog that the next event-loop turn opens: types `name`, sets fragile and
// presses OK (or Cancel when `name` is empty).
void answerNameDialog(const QString& name, bool fragile) {
  QTimer::singleShot(50, [name, fragile] {
    auto* dialog = qobject_cast<ui::ObjectNameDialog*>(QApplication::activeModalWidget());
    QVERIFY2(dialog, "the name dialog did not open");
    if (name.isEmpty()) return dialog->reject();
    dialog->nameEdit().setText(name);
    dialog->fragileBox().setChecked(fragile);
    dialog->accept();
  });
}

const segmentation::ObjectInfo& firstObject(const Workbench& wb) { return wb.scene().current()->markers()[0].object; }

}  // namespace

class ObjectNamingTest : public QObject {
  Q_OBJECT

 private slots:
  void renaming_on_the_image_reaches_scene_prompt_and_archive_and_undoes() {
    ui::WorkbenchSettings settings = test::testSettings();
    settings.archivePath = test::scratch(QStringLiteral("naming.sqlite")).toStdString();
    QFile::remove(QString::fromStdString(settings.archivePath));
    Workbench wb(settings);
    QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
    ui::ImagePanel panel(wb.scene(), wb.loop(), wb.plan());
    ui::PlanEditor editor(wb.plan(), wb.loop(), wb.statuses());
    panel.resize(800, 640);
    panel.show();
    QVERIFY(QTest::qWaitForWindowExposed(&panel));
    QCOMPARE(QString::fromStdString(firstObject(wb).name), QStringLiteral("mug"));
    QVERIFY(firstObject(wb).fragile);
    const cv::Point px = wb.scene().current()->markers()[0].marker().px;
    const QPoint at = panel.view().toWidget(QPointF(px.x, px.y)).toPoint();

    QSignalSpy changed(&wb.scene(), &ui::SceneFacet::sceneChanged);
    answerNameDialog(QStringLiteral("blue coffee mug"), false);
    QTest::mouseDClick(&panel.view(), Qt::LeftButton, Qt::NoModifier, at);
    QTRY_COMPARE(changed.count(), 1);
    QCOMPARE(changed.at(0).at(0).toBool(), false);  // the same frame
    QCOMPARE(QString::fromStdString(firstObject(wb).name), QStringLiteral("blue coffee mug"));
    QVERIFY(!firstObject(wb).fragile);
    QVERIFY(!wb.scene().current()->markers()[0].operatorCorrected);  // naming does not move the marker
    QVERIFY(wb.scene().current()->markers()[0].marker().px == px);
    // the verifier's scene and its scene.json
    QCOMPARE(QString::fromStdString(wb.scene().current()->planScene().objects[0].name), QStringLiteral("blue coffee mug"));
    QVERIFY(wb.scene().current()->sceneJson()["objects"][0]["name"] == "blue coffee mug");
    QVERIFY(wb.scene().current()->sceneJson()["objects"][0]["fragile"] == false);
    const QImage shot = panel.grab().toImage();
    QVERIFY(shot.save(test::scratch(QStringLiteral("renamed_on_image.png"))));

    // the prompt of the next run and the archive's copy of the scene
    QVERIFY(wb.loop().run(QStringLiteral("pick up the blue coffee mug")));
    QVERIFY(wb.waitUntilIdle(120000));
    QVERIFY(!wb.loop().dialogue().entries().empty());
    QVERIFY(QString::fromStdString(wb.loop().dialogue().entries().front().prompt).contains(QStringLiteral("blue coffee mug")));
    auto archive = archive::Archive::open(wb.input().archivePath().toStdString());
    QVERIFY2(archive, archive ? "" : archive.error().c_str());
    auto sessions = (*archive)->sessions();
    QVERIFY(sessions && sessions->size() == 1);
    QVERIFY(QString::fromStdString(sessions->front().scene.dump()).contains(QStringLiteral("blue coffee mug")));

    // a new plan from the loop starts the undo history again: name once more, then undo it
    answerNameDialog(QStringLiteral("red mug"), true);
    QVERIFY(ui::editObjectName(&panel, wb.scene(), 0));
    QCOMPARE(QString::fromStdString(firstObject(wb).name), QStringLiteral("red mug"));
    QVERIFY(editor.undoAction()->isEnabled());
    editor.undoAction()->trigger();
    QCOMPARE(QString::fromStdString(firstObject(wb).name), QStringLiteral("blue coffee mug"));
    QVERIFY(!firstObject(wb).fragile);
    QCOMPARE(QString::fromStdString(wb.scene().current()->planScene().objects[0].name), QStringLiteral("blue coffee mug"));
    wb.editing().undoStack().redo();
    QCOMPARE(QString::fromStdString(firstObject(wb).name), QStringLiteral("red mug"));
    QVERIFY(firstObject(wb).fragile);

    // a saved session keeps the names
    const QString session = test::scratch(QStringLiteral("named.session.json"));
    QVERIFY(wb.input().saveSession(session));
    Workbench again(settings);
    QVERIFY(again.input().openSession(session));
    QVERIFY(again.waitUntilIdle(120000));
    QVERIFY(again.scene().current());
    QCOMPARE(QString::fromStdString(firstObject(again).name), QStringLiteral("red mug"));
    QVERIFY(firstObject(again).fragile);
  }

  void bad_names_and_cancel_leave_the_scene_as_it_was_data() {
    QTest::addColumn<QString>("name");
    QTest::newRow("cancelled") << QString();
    QTest::newRow("only spaces") << QStringLiteral("   ");
    QTest::newRow("a control character") << QStringLiteral("mu\tg");
  }
  void bad_names_and_cancel_leave_the_scene_as_it_was() {
    QFETCH(QString, name);
    Workbench wb(test::testSettings());
    QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
    const auto before = wb.scene().current();
    QSignalSpy messages(&wb.statuses(), &ui::StatusFacet::message);
    answerNameDialog(name, false);
    QVERIFY(!ui::editObjectName(nullptr, wb.scene(), 0));
    QVERIFY(wb.scene().current() == before);
    QCOMPARE(wb.editing().undoStack().count(), 0);
    if (!name.isEmpty()) QVERIFY(!messages.isEmpty());
  }

  void renaming_in_the_3d_view_names_the_object_under_the_marker() {
    GW_REQUIRE_DISPLAY();
    Workbench wb(test::testSettings());
    QVERIFY(test::openAndWait(wb, {test::sampleScene()}));
    ui::ScenePanel panel(wb.scene(), wb.plan());
    panel.resize(800, 640);
    panel.show();
    QVERIFY(QTest::qWaitForWindowExposed(&panel));
    QTRY_VERIFY(panel.view().renders() > 0);
    const auto at = panel.view().widgetPosition(wb.scene().current()->planScene().objects[0].marker);
    QVERIFY(at.has_value());
    QSignalSpy changed(&wb.scene(), &ui::SceneFacet::sceneChanged);
    answerNameDialog(QStringLiteral("cup"), true);
    QTest::mouseDClick(&panel.view(), Qt::LeftButton, Qt::NoModifier, at->toPoint());
    QTRY_COMPARE(changed.count(), 1);
    QCOMPARE(QString::fromStdString(firstObject(wb).name), QStringLiteral("cup"));
    QTRY_VERIFY(panel.view().renders() > 1);
    QVERIFY(panel.grab().toImage().save(test::scratch(QStringLiteral("renamed_in_3d.png"))));
    wb.editing().undoStack().undo();
    QCOMPARE(QString::fromStdString(firstObject(wb).name), QStringLiteral("mug"));
  }
};

GW_TEST_MAIN(ObjectNamingTest)

}  // namespace object_naming_gui_test

#include "object_naming_gui_test.moc"
