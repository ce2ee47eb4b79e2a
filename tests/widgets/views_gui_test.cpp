// Screenshot tests, one per view, of the mug scene after the offline planner's run, against
// tests/widgets/references/*.png with a tolerance (GW_UPDATE_REFERENCES=1 regenerates them);
// and what the 3D view's mouse does: colourings differ, orbit moves the picture, reset brings it
// back, a double-click picks a cloud point; and the 3D view's X connection: none opening leaves a
// view that says so (VTK's own failed connection aborted the process), and an X server resetting
// between its clients does not make a view fail to connect.
#include "dialogue/dialogue_panel.h"
#include "image/image_panel.h"
#include "plan/plan_editor.h"
#include "scene3d/scene_view.h"
#include "support/gui_support.h"
#include "support/test_main.h"

#include <QApplication>
#include <QCheckBox>
#include <QLineF>
#include <QProcess>
#include <QSlider>
#include <QStandardPaths>
#include <QtTest/QtTest>

#include <algorithm>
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
  void a_view_whose_x_connection_does_not_open_says_so_and_the_process_goes_on();
  void a_resetting_x_server_does_not_refuse_a_view_its_connection();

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

namespace {

// Sets DISPLAY for a scope.
struct DisplayVariable {
  QByteArray saved = qgetenv("DISPLAY");
  bool had = qEnvironmentVariableIsSet("DISPLAY");
  explicit DisplayVariable(const QByteArray& value) { qputenv("DISPLAY", value); }
  ~DisplayVariable() { had ? void(qputenv("DISPLAY", saved)) : void(qunsetenv("DISPLAY")); }
};

}  // namespace

void ViewsTest::a_view_whose_x_connection_does_not_open_says_so_and_the_process_goes_on() {
  // A display number no server holds (no lock file, no socket): every try is refused.
  int free = 4900;
  while (QFile::exists(QStringLiteral("/tmp/.X%1-lock").arg(free)) ||
         QFile::exists(QStringLiteral("/tmp/.X11-unix/X%1").arg(free)))
    ++free;
  DisplayVariable display(QByteArray(":") + QByteArray::number(free));
  QVERIFY(ui::openRenderDisplay() == nullptr);
  QVERIFY(ui::OffscreenScene::create() == nullptr);
  ui::ScenePanel panel(wb_->scene(), wb_->plan());
  panel.resize(480, 360);
  QVERIFY(!panel.view().canRender());
  const QImage image = shot(panel);  // paints the notice instead of rendering
  QVERIFY(busyShare(image) > 0.001);
  image.save(test::scratch(QStringLiteral("scene_view_without_x.png")));  // for a look
}

void ViewsTest::a_resetting_x_server_does_not_refuse_a_view_its_connection() {
  const QString xvfb = QStandardPaths::findExecutable(QStringLiteral("Xvfb"));
  const QString xdpyinfo = QStandardPaths::findExecutable(QStringLiteral("xdpyinfo"));
  if (xvfb.isEmpty() || xdpyinfo.isEmpty())
    GW_SKIP_OR_FAIL_UNDER_CI("Xvfb or xdpyinfo is not installed (scripts/install-deps.sh installs both)");
  // A private server without -noreset, on a number it picks itself (-displayfd: no race with
  // other servers): it resets whenever its last client leaves.
  QProcess server;
  server.start(xvfb, {QStringLiteral("-displayfd"), QStringLiteral("1"), QStringLiteral("-screen"),
                      QStringLiteral("0"), QStringLiteral("320x240x24"), QStringLiteral("-nolisten"),
                      QStringLiteral("tcp")});
  QVERIFY2(server.waitForStarted(10000), "Xvfb did not start");
  QByteArray number;
  QVERIFY(QTest::qWaitFor([&] {
    server.waitForReadyRead(100);
    number += server.readAllStandardOutput();
    return number.contains('\n');
  }, 20000));
  const QByteArray name = ":" + number.trimmed();
  DisplayVariable display(name);
  // Three shell loops of short clients keep the server resetting while the connections open.
  const QString loop = QStringLiteral("i=0; f=0; while [ $i -lt 150 ]; do %1 >/dev/null 2>&1 || f=$((f+1)); i=$((i+1)); "
                                      "done; echo $f").arg(xdpyinfo);
  std::vector<std::unique_ptr<QProcess>> clients;
  for (int k = 0; k < 3; ++k) {
    clients.push_back(std::make_unique<QProcess>());
    clients.back()->start(QStringLiteral("bash"), {QStringLiteral("-c"), loop});
  }
  int opened = 0, refused = 0;
  while (std::any_of(clients.begin(), clients.end(), [](const auto& c) { return c->state() != QProcess::NotRunning; })) {
    (ui::openRenderDisplay() ? opened : refused) += 1;
    QCoreApplication::processEvents();
  }
  int loopRefusals = 0;
  for (auto& c : clients) {
    c->waitForFinished(60000);
    loopRefusals += c->readAllStandardOutput().trimmed().toInt();
  }
  server.terminate();
  server.waitForFinished(5000);
  qInfo("FIGURE display %s: %d view connections opened, %d refused; the shell loops' single tries were "
        "refused %d of 450 times", name.constData(), opened, refused, loopRefusals);
  QVERIFY(opened > 0);
  QCOMPARE(refused, 0);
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
