// The Calibrate dialog on a generated cell whose scene file has no camera pose (identity): the
// board on its table is found, its corners drawn on the image and the reprojection error shown;
// Apply moves the scene into the calibrated base frame (within 3 mm of the cell's true camera
// pose), re-perceived, as one undo step that Undo and Redo take back and give again; the
// table-frame guess says GUESS in the dialog and in the sensor status; a missing pose file is
// refused with the reason. The dialog's screenshot is written to the test's scratch folder.
#include "calibration/calibrate_dialog.h"
#include "core/files.h"
#include "core/json_limits.h"
#include "support/gui_support.h"
#include "support/test_main.h"
#include "worldgen/board_scene.h"
#include "worldgen/writer.h"

#include <QLineEdit>
#include <QPushButton>
#include <QUndoStack>
#include <QtTest/QtTest>

#include <fstream>
#include <sstream>

namespace calibrate_dialog_gui_test {

using namespace gw;

namespace {

double mmBetween(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm() * 1000;
}

}  // namespace

class CalibrateDialogTest : public QObject {
  Q_OBJECT

 private slots:
  void a_board_calibrates_the_scene_and_undo_takes_it_back() {
    const QString dir = test::scratch(QStringLiteral("cell"));
    worldgen::WorldgenOptions options;
    options.task = 1;
    options.seed = 3;
    QVERIFY(worldgen::writeWorkCell(options, dir.toStdString()));
    const auto spec = *calibration::parseBoardSpec("charuco:7x5:0.04:0.03:DICT_5X5_100");
    const worldgen::WorkCell cell = worldgen::makeWorkCell(1, 3);
    QVERIFY(worldgen::writeBoardCell(cell, spec, dir.toStdString()));
    // The scene as an uncalibrated camera gives it: no camera_to_base.
    std::ifstream in((dir + "/scene.json").toStdString());
    std::stringstream text;
    text << in.rdbuf();
    auto scene = parseJsonBounded(text.str(), "scene.json");
    QVERIFY(scene);
    scene->erase("camera_to_base");
    QVERIFY(writeFile((dir + "/uncalibrated.json").toStdString(), scene->dump(2)));

    ui::Workbench wb(test::testSettings());
    QVERIFY(test::openAndWait(wb, {dir + "/uncalibrated.json"}));
    QVERIFY(wb.scene().current()->frame().cameraToBase.isApprox(Eigen::Isometry3d::Identity()));

    ui::CalibrateDialog dialog(wb.scene());
    QCOMPARE(dialog.intrinsicsEdit().text(), QStringLiteral("525,525,319.5,239.5"));  // from the frame shown
    dialog.imageEdit().setText(dir + "/board.png");
    QVERIFY(!dialog.detect());  // no pose file yet
    QVERIFY2(dialog.resultText().contains("board's pose file"), qPrintable(dialog.resultText()));
    QVERIFY(!dialog.applyButton().isEnabled());
    dialog.boardPoseEdit().setText(dir + "/board_to_base.json");
    auto st = dialog.detect();
    QVERIFY2(st, st ? "" : st.error().c_str());
    QVERIFY2(dialog.resultText().contains("reprojection error"), qPrintable(dialog.resultText()));
    QVERIFY(dialog.applyButton().isEnabled());
    QVERIFY(!dialog.preview().isNull());
    dialog.resize(900, 820);
    dialog.show();
    QVERIFY(QTest::qWaitForWindowExposed(&dialog));
    const QString shot = test::scratch(QStringLiteral("calibrate_dialog.png"));
    QVERIFY(dialog.grab().save(shot));
    qInfo("dialog screenshot: %s", qPrintable(shot));

    QUndoStack& undo = wb.editing().undoStack();
    const int steps = undo.count();
    st = dialog.apply();
    QVERIFY2(st, st ? "" : st.error().c_str());
    QVERIFY(wb.waitUntilIdle(120000));
    const Eigen::Isometry3d calibrated = wb.scene().current()->frame().cameraToBase;
    const double mm = mmBetween(calibrated, cell.camera.cameraToBase);
    qInfo("applied in the workbench: camera_to_base %.3f mm from the cell's truth", mm);
    QVERIFY2(mm < 3.0, qPrintable(QString::number(mm)));
    QCOMPARE(undo.count(), steps + 1);
    QVERIFY(wb.statuses().status(document::Component::Sensor).reason.contains("calibrated from board.png"));
    undo.undo();
    QVERIFY(wb.waitUntilIdle(120000));
    QVERIFY(wb.scene().current()->frame().cameraToBase.isApprox(Eigen::Isometry3d::Identity()));
    undo.redo();
    QVERIFY(wb.waitUntilIdle(120000));
    QVERIFY(wb.scene().current()->frame().cameraToBase.isApprox(calibrated));

    // The guess: labelled as one in the dialog and in the sensor status once applied.
    ui::CalibrateDialog guess(wb.scene());
    st = guess.guessTableFrame();
    QVERIFY2(st, st ? "" : st.error().c_str());
    QVERIFY(guess.resultText().contains("GUESS"));
    QVERIFY(guess.apply());
    QVERIFY(wb.waitUntilIdle(120000));
    QVERIFY2(wb.statuses().status(document::Component::Sensor).reason.contains("GUESS"),
             qPrintable(wb.statuses().status(document::Component::Sensor).reason));
    // The table frame has z up out of the cell's table: the camera 0.8 m above it.
    QVERIFY(std::abs(wb.scene().current()->frame().cameraToBase.translation().z() - 0.80) < 0.01);
  }
};

GW_TEST_MAIN(CalibrateDialogTest)

}  // namespace calibrate_dialog_gui_test

#include "calibrate_dialog_gui_test.moc"
