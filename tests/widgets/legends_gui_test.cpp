// Legends, units and layout of the views (issue 26): the image view greys the pixels without depth
// in a colour far from both ends of the heatmap's scale and says so in a legend; the depth points'
// colours have a legend in metres; the opacity slider is labelled; the ROI toggle counts its
// regions; the hover readout clears when the mouse leaves and never changes the dock's width. The
// 3D view's reset frames the cloud; waypoints after a failed step are drawn at their planned
// targets, marked not reached; the workspace box is drawn and edited from the view. The confidence
// chart shows a lone point inside its plot and labels its threshold; the dialogue says "plan
// confidence". The settings keep robot limits apart from the robot link and the operator, edit
// the weights as presets or four numbers and browse for paths. Screenshots go to the scratch folder
// (legends_gui_test/*.png) for a look.
#include "common/action_units.h"
#include "dialogue/confidence_chart.h"
#include "dialogue/dialogue_panel.h"
#include "image/image_panel.h"
#include "session/plan_editing.h"
#include "plan/verifier.h"
#include "scene3d/scene_view.h"
#include "settings/settings_dialog.h"
#include "settings/weights_editor.h"
#include "settings/workspace_editor.h"
#include "support/gui_support.h"

#include "common/colormap.h"
#include "support/test_main.h"

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QGroupBox>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSlider>
#include <QTabWidget>
#include <QTimer>
#include <QToolButton>
#include <QtTest/QtTest>

#include <cmath>
#include <memory>

namespace legends_gui_test {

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

double colourDistance(const QColor& a, const QColor& b) {
  return std::hypot(a.red() - b.red(), a.green() - b.green(), a.blue() - b.blue());
}

plan::Scene tabletopScene() {
  const nlohmann::json j = {
      {"image_size", {640, 480}},
      {"objects",
       {{{"name", "mug"}, {"label", 1}, {"fragile", false}, {"marker_base", {0.41, 0.12, 0.05}},
         {"marker_px", {320, 240}}, {"confidence", 0.9},
         {"extent_base", {{"min", {0.37, 0.08, 0.0}}, {"max", {0.45, 0.16, 0.10}}}}}}},
      {"table_plane_base", {0, 0, 1, 0}}};
  auto scene = plan::sceneFromJson(j, "", false);
  return scene ? *scene : plan::Scene{};
}

plan::Plan planOf(const std::vector<std::string>& actions) {
  plan::Plan p;
  for (std::size_t i = 0; i < actions.size(); ++i) {
    plan::PlanStep s;
    s.id = std::to_string(i + 1);
    s.actionText = actions[i];
    s.parse = plan::parseAction(actions[i]);
    p.steps.push_back(std::move(s));
  }
  return p;
}

}  // namespace

class LegendsTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase();
  void pixels_without_depth_are_grey_not_red_and_have_a_legend();
  void depth_points_have_a_legend_in_metres();
  void the_opacity_slider_is_labelled_and_the_roi_toggle_counts_its_regions();
  void the_hover_readout_clears_on_leave_and_keeps_the_dock_width();
  void grasp_force_shows_its_unit();
  void reset_view_frames_the_cloud();
  void waypoints_after_a_failed_step_stay_at_their_planned_targets();
  void the_workspace_box_is_drawn_and_edited_from_the_3d_view();
  void the_confidence_chart_shows_a_lone_point_and_labels_its_threshold();
  void the_dialogue_says_plan_confidence();
  void the_settings_separate_limits_link_and_operator();
  void the_settings_edit_weights_as_presets_or_four_numbers();
  void path_fields_have_browse_buttons();

 private:
  std::unique_ptr<Workbench> wb_;
};

void LegendsTest::initTestCase() {
  wb_ = std::make_unique<Workbench>(test::testSettings());
  QVERIFY(test::openAndWait(*wb_, {test::sampleScene()}));
  QVERIFY(wb_->loop().run(kTask));
  QVERIFY(wb_->waitUntilIdle(120000));
  QVERIFY(!wb_->plan().draft().empty());
}

void LegendsTest::pixels_without_depth_are_grey_not_red_and_have_a_legend() {
  const auto scene = wb_->scene().current();
  const Frame& f = scene->frame();
  int count = 0;
  const QImage overlay = ui::noDepthOverlay(*scene, &count);
  int expected = 0;
  QPoint hole(-1, -1);
  for (int v = 0; v < f.height(); ++v)
    for (int u = 0; u < f.width(); ++u)
      if (!f.hasPoint(u, v)) {
        ++expected;
        if (hole.x() < 0) hole = QPoint(u, v);
      }
  QVERIFY2(expected > 1000, "the mug frame has pixels without depth (its left band)");
  QCOMPARE(count, expected);
  // Drawn where there is no depth, nowhere else; in a colour far from either end of the scale.
  QVERIFY(qAlpha(overlay.pixel(hole)) > 200);
  QCOMPARE(qAlpha(overlay.pixel(scene->markers()[0].marker().px.x, scene->markers()[0].marker().px.y)), 0);
  for (double t : {0.0, 1.0}) QVERIFY(colourDistance(ui::kNoDepthColour, ui::scaleColor(t)) > 120);
  QVERIFY(colourDistance(ui::kNoDepthColour, QColor(200, 0, 0)) > 120);  // the recording's own red

  ui::ImagePanel panel(wb_->scene(), wb_->loop(), wb_->plan());
  panel.resize(720, 600);
  panel.heatmapToggle().setChecked(true);
  const QImage with = shot(panel);
  QVERIFY(with.save(test::scratch(QStringLiteral("no_depth_on.png"))));
  // The first hole pixel in the view: grey now, the recording's red without the layer.
  const QPoint at = panel.view().mapTo(&panel, panel.view().toWidget(QPointF(hole) + QPointF(4.5, 20.5)).toPoint());
  const QColor grey = with.pixelColor(at);
  panel.noDepthToggle().setChecked(false);
  const QImage without = shot(panel);
  const QColor raw = without.pixelColor(at);
  qInfo("pixel without depth: %s with the layer, %s without", qPrintable(grey.name()), qPrintable(raw.name()));
  // Grey (its hatch a little lighter), whatever shows through it: no channel stands out.
  QVERIFY2(std::max({grey.red(), grey.green(), grey.blue()}) - std::min({grey.red(), grey.green(), grey.blue()}) < 40,
           qPrintable(grey.name()));
  QVERIFY(colourDistance(grey, raw) > 60);
  // The legend (bottom left) is drawn only with the layer.
  const QRect legend(panel.view().mapTo(&panel, QPoint(8, panel.view().height() - 40)), QSize(160, 30));
  QVERIFY(test::compareImages(with.copy(legend), without.copy(legend)).meanAbs > 10);
}

void LegendsTest::depth_points_have_a_legend_in_metres() {
  const auto scene = wb_->scene().current();
  std::pair<double, double> range{0, 0};
  ui::depthOverlay(*scene, 6, &range);
  const Frame& f = scene->frame();
  double lo = INFINITY, hi = -INFINITY;
  for (int v = 0; v < f.height(); v += 6)
    for (int u = 0; u < f.width(); u += 6)
      if (f.hasPoint(u, v)) lo = std::min(lo, f.pointCamera(u, v).z()), hi = std::max(hi, f.pointCamera(u, v).z());
  QCOMPARE(range.first, lo);
  QCOMPARE(range.second, hi);
  QVERIFY(range.first > 0.2 && range.second < 5);
  ui::ImagePanel panel(wb_->scene(), wb_->loop(), wb_->plan());
  panel.resize(720, 600);
  panel.noDepthToggle().setChecked(false);
  const QImage plain = shot(panel);
  panel.depthToggle().setChecked(true);
  const QImage depth = shot(panel);
  QVERIFY(depth.save(test::scratch(QStringLiteral("depth_points.png"))));
  const QRect legend(panel.view().mapTo(&panel, QPoint(8, panel.view().height() - 60)), QSize(200, 50));
  QVERIFY(test::compareImages(plain.copy(legend), depth.copy(legend)).meanAbs > 10);
}

void LegendsTest::the_opacity_slider_is_labelled_and_the_roi_toggle_counts_its_regions() {
  ui::ImagePanel panel(wb_->scene(), wb_->loop(), wb_->plan());
  shot(panel);
  QLabel* label = nullptr;
  for (QLabel* l : panel.findChildren<QLabel*>())
    if (l->buddy() == &panel.opacitySlider()) label = l;
  QVERIFY2(label, "the opacity slider has a label");
  QCOMPARE(label->text(), QStringLiteral("Opacity"));
  QVERIFY(label->isVisible());
  std::size_t rois = 0;
  if (const auto& outcome = wb_->loop().outcome())
    for (const auto& it : outcome->iterations) rois += it.roi ? 1 : 0;
  QCOMPARE(panel.roiToggle().text(), QStringLiteral("ROI (%1)").arg(rois));
  QCOMPARE(panel.roiToggle().isEnabled(), rois > 0);
  QVERIFY(!panel.roiToggle().toolTip().isEmpty());
}

void LegendsTest::the_hover_readout_clears_on_leave_and_keeps_the_dock_width() {
  ui::ImagePanel panel(wb_->scene(), wb_->loop(), wb_->plan());
  panel.resize(420, 500);
  shot(panel);
  const int widthBefore = panel.minimumSizeHint().width();
  const int heightBefore = panel.readout().height();
  const auto& m = wb_->scene().current()->markers()[0].marker();
  const QPoint over = panel.view().toWidget(QPointF(m.px.x, m.px.y)).toPoint() + QPoint(3, 3);
  QTest::mouseMove(&panel.view(), over);
  QApplication::processEvents();
  const QString text = panel.readoutText();
  QVERIFY2(text.contains(QStringLiteral("base")) && text.contains(QStringLiteral("H4")), qPrintable(text));
  QCOMPARE(panel.readout().text(), text);
  // A long readout asks for no more width and no more height than the empty one.
  QCOMPARE(panel.minimumSizeHint().width(), widthBefore);
  QCOMPARE(panel.readout().height(), heightBefore);
  QVERIFY(panel.readout().sizeHint().width() <= panel.width() || panel.readout().sizePolicy().horizontalPolicy() == QSizePolicy::Ignored);
  QEvent leave(QEvent::Leave);
  QApplication::sendEvent(&panel.view(), &leave);
  QCOMPARE(panel.readoutText(), QString());
  QVERIFY(panel.readout().text().startsWith(QStringLiteral("Hover the image")));
  QCOMPARE(panel.minimumSizeHint().width(), widthBefore);
}

void LegendsTest::grasp_force_shows_its_unit() {
  auto text = [](const char* action) { return ui::parametersWithUnits(*plan::parseAction(action).action); };
  QCOMPARE(text("grasp(5)"), QStringLiteral("5 N"));
  QCOMPARE(text("grasp('mug', force=2.5)"), QStringLiteral("'mug', 2.5 N"));
  QCOMPARE(text("move_to([0.45, 0.1, 0.3])"), QStringLiteral("[0.45, 0.10, 0.30] m"));
  QCOMPARE(text("move_to([0.45, 0.1, 0.3], speed=0.1)"), QStringLiteral("[0.45, 0.10, 0.30] m, speed 0.1 m/s"));
  QCOMPARE(text("rotate(90)"), QStringLiteral("about z, 90\u00b0"));
  QCOMPARE(text("rotate(roll=10, pitch=0, yaw=90)"), QStringLiteral("roll 10\u00b0, pitch 0\u00b0, yaw 90\u00b0"));
  QCOMPARE(text("release()"), QString());
}

void LegendsTest::reset_view_frames_the_cloud() {
  GW_REQUIRE_DISPLAY();
  ui::ScenePanel panel(wb_->scene(), wb_->plan());
  panel.resize(720, 560);
  shot(panel);
  ui::SceneView& view = panel.view();
  view.orbit(60, 25);
  view.setHighlight(std::nullopt, -1);
  shot(panel);
  view.resetView();
  const QImage image = shot(panel);
  QVERIFY(image.save(test::scratch(QStringLiteral("reset_view.png"))));
  const auto cloud = document::cloudPoints(*wb_->scene().current(), 20000);
  int inside = 0;
  for (const auto& p : cloud.base) inside += view.widgetPosition(p.cast<double>()) ? 1 : 0;
  const double share = double(inside) / double(cloud.base.size());
  qInfo("after a reset %.1f %% of the cloud's points are in the view", share * 100);
  QVERIFY(share > 0.97);
}

void LegendsTest::waypoints_after_a_failed_step_stay_at_their_planned_targets() {
  ui::PlanEditing e;
  auto scene = std::make_shared<plan::Scene>(tabletopScene());
  e.draft().setVerifier([scene](const plan::Plan& p) { return plan::verifyPlan(p, *scene, "pick up the mug"); });
  // Step 2 goes 20 cm into the table: the robot stops there; steps 3 and 4 never run.
  e.loadPlan(planOf({"move_to([0.41, 0.12, 0.25])", "move_to([0.41, 0.12, -0.2])", "move_to([0.30, -0.10, 0.30])",
                     "move_to([0.55, 0.20, 0.30])"}),
             1);
  const auto path = document::planPath(e.draft());
  QCOMPARE(path.size(), std::size_t(4));
  QVERIFY(path[0].reached);
  QVERIFY((path[0].position - Eigen::Vector3d(0.41, 0.12, 0.25)).norm() < 1e-6);
  for (std::size_t i = 1; i < 4; ++i) QVERIFY2(!path[i].reached, qPrintable(QStringLiteral("step %1").arg(i + 1)));
  QVERIFY((path[2].position - Eigen::Vector3d(0.30, -0.10, 0.30)).norm() < 1e-6);
  QVERIFY((path[3].position - Eigen::Vector3d(0.55, 0.20, 0.30)).norm() < 1e-6);
  GW_REQUIRE_DISPLAY();
  ui::SceneView view;
  view.resize(640, 480);
  document::SceneGeometry g;
  g.path = path;
  view.setGeometry3D(g, Eigen::Isometry3d::Identity(), true);
  const QImage image = shot(view);
  QVERIFY(image.save(test::scratch(QStringLiteral("not_reached.png"))));
  // Each later waypoint shows at its own place in the picture, apart from the last pose reached.
  const auto reached = view.widgetPosition(path[0].position);
  QVERIFY(reached);
  for (std::size_t i = 2; i < 4; ++i) {
    const auto at = view.widgetPosition(path[i].position);
    QVERIFY(at);
    QVERIFY(QLineF(*at, *reached).length() > 40);
  }
}

void LegendsTest::the_workspace_box_is_drawn_and_edited_from_the_3d_view() {
  GW_REQUIRE_DISPLAY();
  ui::SceneView plain, boxed;
  document::SceneGeometry g;
  document::Waypoint w;
  w.position = {0.4, 0, 0.2};
  g.path = {w};
  for (auto* v : {&plain, &boxed}) v->resize(640, 480);
  plain.setGeometry3D(g, Eigen::Isometry3d::Identity(), true);
  g.workspace = segmentation::WorkspaceBox{Eigen::Vector3d(0.2, -0.3, 0), Eigen::Vector3d(0.7, 0.3, 0.4)};
  boxed.setGeometry3D(g, Eigen::Isometry3d::Identity(), true);
  const QImage a = shot(plain), b = shot(boxed);
  QVERIFY(b.save(test::scratch(QStringLiteral("workspace_box.png"))));
  int amber = 0;
  for (int y = 0; y < b.height(); ++y)
    for (int x = 0; x < b.width(); ++x) {
      const QColor c = b.pixelColor(x, y), o = a.pixelColor(x, y);
      amber += c != o && c.red() > 200 && c.green() > 140 && c.green() < 210 && c.blue() < 110;
    }
  QVERIFY2(amber > 300, qPrintable(QStringLiteral("%1 amber pixels").arg(amber)));

  // Edited from the view: the setting changes, the frame is perceived again, the box is drawn.
  ui::ScenePanel panel(wb_->scene(), wb_->plan(), wb_->settings());
  panel.resize(720, 560);
  shot(panel);
  auto* button = panel.findChild<QToolButton*>(QStringLiteral("editWorkspace"));
  QVERIFY(button && button->isVisible());
  const std::string before = wb_->settings().get().workspace;
  const bool changed = panel.editWorkspace([](ui::WorkspaceDialog& d) {
    d.editor().fixedToggle().setChecked(true);
    const double lo[3] = {0.1, -0.2, -0.05}, hi[3] = {0.9, 0.6, 0.5};
    for (int a = 0; a < 3; ++a) d.editor().minBox(a).setValue(lo[a]), d.editor().maxBox(a).setValue(hi[a]);
    QTimer::singleShot(0, &d, [&d] { d.accept(); });
  });
  QVERIFY(changed);
  QCOMPARE(wb_->settings().get().workspace, std::string("0.100,-0.200,-0.050,0.900,0.600,0.500"));
  QVERIFY(wb_->waitUntilIdle(120000));
  const QImage edited = shot(panel);
  QVERIFY(edited.save(test::scratch(QStringLiteral("workspace_edited.png"))));
  const auto& shown = panel.view().shownGeometry();
  QVERIFY(shown.workspace.has_value());
  QVERIFY((shown.workspace->min - Eigen::Vector3d(0.1, -0.2, -0.05)).norm() < 1e-9);
  QVERIFY((shown.workspace->max - Eigen::Vector3d(0.9, 0.6, 0.5)).norm() < 1e-9);
  QVERIFY(panel.view().widgetPosition((shown.workspace->min + shown.workspace->max) / 2).has_value());
  // A box whose minimum is not below its maximum is refused in the dialog.
  ui::WorkspaceDialog bad("", std::nullopt);
  bad.editor().fixedToggle().setChecked(true);
  bad.editor().minBox(0).setValue(1.0);
  bad.editor().maxBox(0).setValue(0.5);
  bad.accept();
  QCOMPARE(bad.result(), int(QDialog::Rejected));
  // Back to the default.
  ui::WorkbenchSettings s = wb_->settings().get();
  s.workspace = before;
  wb_->settings().set(s);
  QVERIFY(wb_->waitUntilIdle(120000));
}

void LegendsTest::the_confidence_chart_shows_a_lone_point_and_labels_its_threshold() {
  ui::ConfidenceChart chart;
  chart.resize(420, 200);
  chart.setSeries({{1, 1.0}}, 0.8, 5);
  const QImage image = shot(chart);
  QVERIFY(image.save(test::scratch(QStringLiteral("confidence_chart.png"))));
  QCOMPARE(chart.pointCount(), 1);
  const QRectF area = chart.plotArea();
  const QPointF p = chart.pointPosition(0);
  qInfo("plot area %.0f,%.0f %.0fx%.0f, the point at %.0f,%.0f", area.x(), area.y(), area.width(), area.height(), p.x(), p.y());
  // Inside the plot by more than the marker's radius on every side.
  QVERIFY(p.x() > area.left() + 8 && p.x() < area.right() - 8);
  QVERIFY(p.y() > area.top() + 4 && p.y() < area.bottom() - 8);
  QVERIFY2(chart.thresholdLabel().contains(QStringLiteral("0.80")), qPrintable(chart.thresholdLabel()));
  const QRectF label = chart.thresholdLabelRect();
  QVERIFY(area.contains(label.center()));
}

void LegendsTest::the_dialogue_says_plan_confidence() {
  ui::DialoguePanel panel(wb_->loop(), wb_->plan(), wb_->settings());
  panel.resize(640, 720);
  QVERIFY(panel.cardCount() >= 1);
  const QImage image = shot(panel);
  QVERIFY(image.save(test::scratch(QStringLiteral("dialogue.png"))));
  bool planConfidence = false, bare = false;
  for (QLabel* l : panel.findChildren<QLabel*>()) {
    planConfidence |= l->text().contains(QStringLiteral("plan confidence"));
    bare |= l->text().contains(QStringLiteral("&middot; confidence"));
  }
  QVERIFY(planConfidence);
  QVERIFY(!bare);
}

void LegendsTest::the_settings_separate_limits_link_and_operator() {
  ui::SettingsDialog dialog(test::testSettings());
  auto* tabs = dialog.findChild<QTabWidget*>(QStringLiteral("settingsTabs"));
  QVERIFY(tabs);
  QStringList titles;
  for (int i = 0; i < tabs->count(); ++i) titles << tabs->tabText(i);
  QVERIFY2(titles.contains(QStringLiteral("Robot limits")), qPrintable(titles.join(QStringLiteral(", "))));
  const int limits = int(titles.indexOf(QStringLiteral("Robot limits")));
  // The limits page holds no rosbridge topic and no operator.
  for (QLineEdit* e : tabs->widget(limits)->findChildren<QLineEdit*>())
    QVERIFY2(!e->text().startsWith(QLatin1Char('/')) && e->text() != QString::fromStdString(test::testSettings().rosbridgeUrl),
             qPrintable(e->text()));
  auto* link = dialog.findChild<QGroupBox*>(QStringLiteral("robotLinkGroup"));
  auto* people = dialog.findChild<QGroupBox*>(QStringLiteral("operatorGroup"));
  QVERIFY(link && people);
  QVERIFY(link != people && !link->isAncestorOf(people) && !people->isAncestorOf(link));
  QVERIFY(!tabs->widget(limits)->isAncestorOf(link));
  // The workspace is edited as a box there, and round-trips.
  auto* workspace = dialog.findChild<ui::WorkspaceEditor*>(QStringLiteral("workspace"));
  QVERIFY(workspace && tabs->widget(limits)->isAncestorOf(workspace));
  workspace->setText("0,-0.5,0,1,0.5,0.8");
  QCOMPARE(dialog.settings().workspace, std::string("0,-0.5,0,1,0.5,0.8"));  // unchanged: as given
  workspace->maxBox(2).setValue(0.9);
  QCOMPARE(dialog.settings().workspace, std::string("0.000,-0.500,0.000,1.000,0.500,0.900"));
  QVERIFY(dialog.settings().validate());
  workspace->fixedToggle().setChecked(false);
  QCOMPARE(dialog.settings().workspace, std::string());
  // Each page, kept for a look.
  dialog.resize(720, 560);
  for (int i = 0; i < tabs->count(); ++i) {
    tabs->setCurrentIndex(i);
    QVERIFY(shot(dialog).save(test::scratch(QStringLiteral("settings_page_%1.png").arg(i + 1))));
  }
  ui::WorkspaceDialog small("0,-0.5,0,1,0.5,0.8", std::nullopt);
  QVERIFY(shot(small).save(test::scratch(QStringLiteral("workspace_dialog.png"))));
}

void LegendsTest::the_settings_edit_weights_as_presets_or_four_numbers() {
  ui::WorkbenchSettings s = test::testSettings();
  s.weights = "precision";
  ui::SettingsDialog dialog(s);
  auto* weights = dialog.findChild<ui::WeightsEditor*>(QStringLiteral("weights"));
  QVERIFY(weights);
  QCOMPARE(weights->presetBox().currentText(), QStringLiteral("precision"));
  QCOMPARE(weights->lambdaBox(0).value(), 2.0);  // the preset's lambdas shown, greyed
  QVERIFY(!weights->lambdaBox(0).isEnabled());
  // The toolbar's presets, and custom.
  QStringList items;
  for (int i = 0; i < weights->presetBox().count(); ++i) items << weights->presetBox().itemText(i);
  QCOMPARE(items, (QStringList{"default", "precision", "dynamic", "cluttered", "custom"}));
  weights->presetBox().setCurrentIndex(int(items.indexOf(QStringLiteral("custom"))));
  QVERIFY(weights->lambdaBox(0).isEnabled());
  weights->lambdaBox(2).setValue(0.25);
  QCOMPARE(dialog.settings().weights, std::string("2,2,0.25,0.5"));
  QVERIFY(dialog.settings().validate());
  // A custom text comes back as custom with its numbers.
  ui::WeightsEditor again;
  again.setText("1,0.5,3,0");
  QCOMPARE(again.presetBox().currentText(), QStringLiteral("custom"));
  QCOMPARE(again.lambdaBox(2).value(), 3.0);
  QCOMPARE(again.text(), std::string("1,0.5,3,0"));
  // Settings opened and accepted unchanged give back the same texts: no new perception follows.
  ui::WorkbenchSettings t = test::testSettings();
  t.weights = "1.0,0.50,3,0";
  t.workspace = "0,-1,0,1,1,1";
  ui::SettingsDialog untouched(t);
  QCOMPARE(untouched.settings().weights, t.weights);
  QCOMPARE(untouched.settings().workspace, t.workspace);
}

void LegendsTest::path_fields_have_browse_buttons() {
  ui::SettingsDialog dialog(test::testSettings());
  for (const char* name : {"promptsFolder", "archiveFile", "outboxFolder"}) {
    auto* field = dialog.findChild<QLineEdit*>(QString::fromLatin1(name));
    auto* browse = dialog.findChild<QPushButton*>(QString::fromLatin1(name) + QStringLiteral("Browse"));
    QVERIFY2(field && browse, name);
    QCOMPARE(browse->parentWidget(), field->parentWidget());  // beside its field
    QCOMPARE(browse->text(), QStringLiteral("Browse..."));
  }
}

int testMain(int argc, char** argv) {
  if (!qEnvironmentVariableIsSet("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  LegendsTest test;
  return QTest::qExec(&test, argc, argv);
}

GW_TEST_CUSTOM_MAIN(testMain)

}  // namespace legends_gui_test

#include "legends_gui_test.moc"
