// Screenshot tests, one per view, of the mug scene after the offline planner's run, against
// tests/widgets/references/*.png with a tolerance (GW_UPDATE_REFERENCES=1 regenerates them);
// and what the 3D view's mouse does: colourings differ, orbit moves the picture, reset brings it
// back, a double-click picks a cloud point.
#include "dialogue/dialogue_panel.h"
#include "image/image_panel.h"
#include "plan/plan_editor.h"
#include "scene3d/scene_view.h"
#include "support/gui_support.h"
#include "support/test_main.h"

#include <QApplication>
#include <QCheckBox>
#include <QLineF>
#include <QSlider>
#include <QtTest/QtTest>

#include <memory>

namespace views_gui_test {

using namespace gw;
using ui::Workbench;

namespace {

const QString kTask = QStringLiteral("pick up the mug and place it 20 cm to the left");

QImage shot(QWidget& w) {
  w.show();
  if (!QTest::qWaitForWindowExposed(&w)) qWarning("the widget was not exposed");
  QApplication::processEvents();
  return w.grab().toImage();
}

// Share of pixels that differ from the most common colour: near 0 for an empty picture.
double busyShare(const QImage& image) {
  QHash<QRgb, int> counts;
  const QImage img = image.convertToFormat(QImage::Format_RGB32);
  for (int y = 0; y < img.height(); y += 2)
    for (int x = 0; x < img.width(); x += 2) ++counts[img.pixel(x, y)];
  int most = 0;
  for (int c : counts) most = std::max(most, c);
  return 1.0 - static_cast<double>(most) / ((img.width() / 2 + 1) * (img.height() / 2 + 1));
}

}  // namespace

class ViewsTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase();
  void image_view_with_masks_markers_and_heatmap_matches_its_reference();
  void heatmap_toggle_and_opacity_change_the_picture();
  void a_changed_view_falls_outside_the_reference_tolerance();
  void scene_view_with_cloud_markers_and_path_matches_its_reference();
  void scene_view_colourings_differ_and_orbit_and_reset_work();
  void scene_view_double_click_picks_a_cloud_point();
  void dialogue_panel_matches_its_reference();
  void plan_editor_matches_its_reference();

 private:
  std::unique_ptr<Workbench> wb_;
};

void ViewsTest::initTestCase() {
  wb_ = std::make_unique<Workbench>(test::testSettings());
  QVERIFY(test::openAndWait(*wb_, {test::sampleScene()}));
  QVERIFY(wb_->loop().run(kTask));
  QVERIFY(wb_->waitUntilIdle(120000));
  QVERIFY(!wb_->plan().draft().empty());
}

void ViewsTest::image_view_with_masks_markers_and_heatmap_matches_its_reference() {
  ui::ImagePanel panel(wb_->scene(), wb_->loop(), wb_->plan());
  panel.resize(720, 600);
  panel.heatmapToggle().setChecked(true);
  panel.opacitySlider().setValue(50);
  const QImage image = shot(panel);
  QVERIFY(busyShare(image) > 0.5);
  const QString why = test::matchReference(image, QStringLiteral("image_view"));
  QVERIFY2(why.isEmpty(), qPrintable(why));
}

void ViewsTest::heatmap_toggle_and_opacity_change_the_picture() {
  ui::ImagePanel panel(wb_->scene(), wb_->loop(), wb_->plan());
  panel.resize(720, 600);
  const QImage plain = shot(panel);
  panel.heatmapToggle().setChecked(true);
  panel.opacitySlider().setValue(100);
  const QImage full = shot(panel);
  panel.opacitySlider().setValue(20);
  const QImage faint = shot(panel);
  const double strong = test::compareImages(plain, full).meanAbs, weak = test::compareImages(plain, faint).meanAbs;
  qInfo("mean difference from the plain image: opacity 1.0 -> %.1f, 0.2 -> %.1f", strong, weak);
  QVERIFY(strong > 10);
  QVERIFY(weak < strong);
}

// The comparison can fail: the image view without its heatmap is not the reference with it.
void ViewsTest::a_changed_view_falls_outside_the_reference_tolerance() {
  if (qEnvironmentVariable("GW_UPDATE_REFERENCES") == QLatin1String("1")) GW_SKIP_OR_FAIL_UNDER_CI("references are being written (GW_UPDATE_REFERENCES=1)");
  ui::ImagePanel panel(wb_->scene(), wb_->loop(), wb_->plan());
  panel.resize(720, 600);
  const QImage plain = shot(panel);
  const QImage reference(QStringLiteral(GW_SOURCE_DIR "/tests/widgets/references/image_view.png"));
  QVERIFY(!reference.isNull());
  const test::ImageDifference d = test::compareImages(plain, reference);
  qInfo("without the heatmap: mean %.2f, changed %.2f%%", d.meanAbs, d.changedShare * 100);
  QVERIFY(d.meanAbs > 6.0 || d.changedShare > 0.03);
}

void ViewsTest::scene_view_with_cloud_markers_and_path_matches_its_reference() {
  GW_REQUIRE_DISPLAY();
  ui::ScenePanel panel(wb_->scene(), wb_->plan());
  panel.resize(720, 560);
  QVERIFY(panel.view().canRender());
  const QImage image = shot(panel);
  QVERIFY(busyShare(image) > 0.3);
  const QString why = test::matchReference(image, QStringLiteral("scene_view"));
  QVERIFY2(why.isEmpty(), qPrintable(why));
}

void ViewsTest::scene_view_colourings_differ_and_orbit_and_reset_work() {
  GW_REQUIRE_DISPLAY();
  ui::ScenePanel panel(wb_->scene(), wb_->plan());
  panel.resize(640, 480);
  const QImage rgb = shot(panel);
  panel.view().setColoring(document::CloudColoring::Confidence);
  const QImage confidence = shot(panel);
  panel.view().setColoring(document::CloudColoring::Height);
  const QImage height = shot(panel);
  panel.view().setColoring(document::CloudColoring::Rgb);
  QVERIFY(test::compareImages(rgb, confidence).meanAbs > 2);
  QVERIFY(test::compareImages(confidence, height).meanAbs > 2);
  panel.view().orbit(35, 15);
  const QImage orbited = shot(panel);
  QVERIFY(test::compareImages(rgb, orbited).meanAbs > 2);
  panel.view().resetView();
  const QImage back = shot(panel);
  QVERIFY(test::compareImages(rgb, back).meanAbs < 1);
}

void ViewsTest::scene_view_double_click_picks_a_cloud_point() {
  GW_REQUIRE_DISPLAY();
  ui::ScenePanel panel(wb_->scene(), wb_->plan());
  panel.resize(640, 480);
  shot(panel);
  ui::SceneView& view = panel.view();
  std::vector<Eigen::Vector3d> picks;
  connect(&view, &ui::SceneView::pointPicked, this, [&picks](const Eigen::Vector3d& q) { picks.push_back(q); });
  // A cloud point well away from the marker (a double click on a marker edits the object).
  const auto marker = view.widgetPosition(wb_->scene().current()->markers()[0].marker().base);
  QVERIFY(marker.has_value());
  std::optional<QPointF> at;
  for (const auto& q : document::cloudPoints(*wb_->scene().current()).base) {
    const auto w = view.widgetPosition(q.cast<double>());
    if (w && QLineF(*w, *marker).length() > 60 && view.rect().adjusted(40, 40, -40, -40).contains(w->toPoint())) {
      at = w;
      break;
    }
  }
  QVERIFY(at.has_value());
  QTest::mouseDClick(&view, Qt::LeftButton, Qt::NoModifier, at->toPoint());
  QCOMPARE(picks.size(), std::size_t(1));
  const Eigen::Vector3d p = picks.front();
  // The pick is a point of the frame's cloud, in the base frame.
  const auto cloud = document::cloudPoints(*wb_->scene().current());
  double nearest = 1e9;
  for (const auto& q : cloud.base) nearest = std::min(nearest, (q.cast<double>() - p).norm());
  QVERIFY(nearest < 1e-4);
}

void ViewsTest::dialogue_panel_matches_its_reference() {
  ui::DialoguePanel panel(wb_->loop(), wb_->plan(), wb_->settings());
  panel.resize(640, 720);
  QVERIFY(panel.cardCount() >= 1);
  const QString why = test::matchReference(shot(panel), QStringLiteral("dialogue_panel"));
  QVERIFY2(why.isEmpty(), qPrintable(why));
}

void ViewsTest::plan_editor_matches_its_reference() {
  ui::PlanEditor editor(wb_->plan(), wb_->loop(), wb_->statuses());
  editor.resize(760, 420);
  const QString why = test::matchReference(shot(editor), QStringLiteral("plan_editor"));
  QVERIFY2(why.isEmpty(), qPrintable(why));
}

int testMain(int argc, char** argv) {
  if (!qEnvironmentVariableIsSet("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  ViewsTest test;
  return QTest::qExec(&test, argc, argv);
}

GW_TEST_CUSTOM_MAIN(testMain)

}  // namespace views_gui_test

#include "views_gui_test.moc"
