#include "scene3d/scene_view.h"

#include "common/overlay.h"
#include "common/resources.h"
#include "image/object_name_dialog.h"
#include "session/plan_facet.h"
#include "session/scene_facet.h"
#include "session/settings_facet.h"
#include "settings/workspace_editor.h"

#include <QComboBox>
#include <QContextMenuEvent>
#include <QPainter>
#include <QPen>
#include <QPolygonF>
#include <QHBoxLayout>
#include <QKeyEvent>
#include <QLabel>
#include <QMenu>
#include <QMouseEvent>
#include <QPainter>
#include <QToolButton>
#include <QToolTip>
#include <QVBoxLayout>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>

namespace gw::ui {

SceneView::SceneView(QWidget* parent) : QWidget(parent) {
  setMinimumSize(160, 120);
  setFocusPolicy(Qt::ClickFocus);
  setAttribute(Qt::WA_OpaquePaintEvent);
  setMouseTracking(true);  // hovering a path segment shows its clearance
  scene_ = OffscreenScene::create();
  geometryDue_.setSingleShot(true);
  connect(&geometryDue_, &QTimer::timeout, this, [this] { update(); });
}

SceneView::~SceneView() = default;

void SceneView::setGeometry3D(const document::SceneGeometry& geometry, const Eigen::Isometry3d& cameraToBase, bool reset) {
  geometry_ = geometry;
  cameraToBase_ = cameraToBase;
  makeGeometry_ = nullptr;
  rebuild(reset);
}

void SceneView::requestGeometry(std::function<Geometry()> make, bool reset) {
  makeGeometry_ = std::move(make);
  rebuild(reset);
}

void SceneView::rebuild(bool reset) {
  geometryPending_ = true;
  resetPending_ = resetPending_ || reset;
  if (geometryDue_.isActive()) return;  // the scene before it was not drawn yet: this one will be
  const qint64 since = sinceBuilt_.isValid() ? sinceBuilt_.elapsed() : lastBuildCostMs_;
  geometryDue_.start(int(std::clamp<qint64>(2 * lastBuildCostMs_ - since, 0, 1000)));
}

void SceneView::buildPendingGeometry() {
  if (!scene_ || !geometryPending_) return;
  if (makeGeometry_) {
    Geometry made = makeGeometry_();
    geometry_ = std::move(made.geometry);
    cameraToBase_ = made.cameraToBase;
    makeGeometry_ = nullptr;
  }
  scene_->setGeometry(geometry_, coloring_, resetPending_, cameraToBase_);
  scene_->setPicked(picked_);
  geometryPending_ = resetPending_ = false;
  dirty_ = true;
}

const OffscreenScene* SceneView::offscreen() {
  buildPendingGeometry();
  return scene_.get();
}

void SceneView::clearPicked() {
  if (!picked_) return;
  picked_.reset();
  rebuild(false);
}

const document::SceneGeometry& SceneView::shownGeometry() {
  buildPendingGeometry();
  return geometry_;
}

void SceneView::setColoring(document::CloudColoring coloring) {
  coloring_ = coloring;
  rebuild(false);
}

void SceneView::setHighlight(std::optional<Eigen::Vector3d> point, int row) {
  highlightedRow_ = row;
  buildPendingGeometry();
  if (scene_) scene_->setHighlight(point);
  dirty_ = true;
  update();
}

void SceneView::setArm(std::optional<document::ArmGlyph> arm) {
  arm_ = std::move(arm);
  if (!scene_) return;
  buildPendingGeometry();
  scene_->setArm(arm_);
  dirty_ = true;
  update();
}

void SceneView::setCurrentStep(std::optional<std::size_t> row) {
  currentStep_ = row;
  if (!scene_) return;
  buildPendingGeometry();
  scene_->setCurrentStep(row);
  dirty_ = true;
  update();
}

void SceneView::resetView() {
  if (!scene_) return;
  buildPendingGeometry();
  scene_->resetCamera();
  dirty_ = true;
  update();
}

void SceneView::orbit(double dx, double dy) {
  if (!scene_) return;
  buildPendingGeometry();
  scene_->orbit(dx, dy);
  dirty_ = true;
  update();
}

std::optional<Eigen::Vector3d> SceneView::pickAt(QPoint at) {
  if (!scene_) return std::nullopt;
  renderIfDirty();  // builds pending geometry: the pick is in what is shown
  picked_ = scene_->pick(at);
  scene_->setPicked(picked_);
  dirty_ = true;
  update();
  if (picked_) emit pointPicked(*picked_);
  return picked_;
}

std::optional<QPointF> SceneView::widgetPosition(const Eigen::Vector3d& base) const {
  return scene_ ? scene_->project(base) : std::nullopt;
}

void SceneView::renderIfDirty() {
  if (!dirty_ && !geometryPending_ && frame_.size() == size()) return;
  QElapsedTimer cost;
  cost.start();
  const bool building = geometryPending_;
  buildPendingGeometry();
  frame_ = scene_->render(width(), height());
  dirty_ = false;
  ++renders_;
  if (building) {
    lastBuildCostMs_ = cost.elapsed();
    sinceBuilt_.start();
  }
}

void SceneView::paintEvent(QPaintEvent*) {
  QPainter p(this);
  if (!scene_) {
    p.fillRect(rect(), QColor(40, 40, 44));
    p.setPen(QColor(220, 220, 220));
    p.drawText(rect(), Qt::AlignCenter | Qt::TextWordWrap,
               qEnvironmentVariableIsEmpty("DISPLAY")
                   ? tr("The 3D view needs an X display (VTK renders through GLX).\nRun under xvfb-run when there is no screen.")
                   : tr("The 3D view could not connect to the X display %1 (VTK renders through GLX).\nCheck that it runs, "
                        "then start Groundwork again.")
                         .arg(qEnvironmentVariable("DISPLAY")));
    return;
  }
  renderIfDirty();
  p.drawImage(0, 0, frame_);
  p.setRenderHint(QPainter::Antialiasing);
  paintLabels(p);
  p.setPen(QColor(200, 200, 200));
  p.drawText(rect().adjusted(6, 4, -6, -4), Qt::AlignLeft | Qt::AlignBottom,
             tr("drag: orbit   right-drag: pan   wheel: zoom   double-click: pick   R: reset"));
}

void SceneView::setMovedObjects(std::vector<MovedMark3D> moved) {
  moved_ = std::move(moved);
  update();
}

// Labels are placed one by one where they overlap none placed before (a leader line ties each
// to its point): the axes' letters first, so they keep their places; then each moved object's
// mark (a dashed ghost where it was, an arrow, a ring where it is, about 4 cm across in the
// picture's scale there), its ring kept clear of every label after it, and its label; then the
// markers, the path's steps, the workspace and the picked point.
void SceneView::paintLabels(QPainter& p) const {
  struct Request {
    Eigen::Vector3d at;
    QString text;
    QColor colour;
  };
  const std::vector<Request> axes = {{{0.21, 0, 0}, QStringLiteral("x"), QColor(255, 110, 110)},
                                     {{0, 0.21, 0}, QStringLiteral("y"), QColor(120, 230, 120)},
                                     {{0, 0, 0.21}, QStringLiteral("z"), QColor(130, 170, 255)},
                                     {{0, 0, 0}, tr("base"), QColor(230, 230, 230)}};
  std::vector<Request> requests;
  for (const auto& m : geometry_.markers)
    requests.push_back({m.position, QString::fromStdString(m.label), m.corrected ? QColor(255, 170, 60) : QColor(255, 120, 120)});
  // Steps that end at the same point (the approach above an object and the lift back to it)
  // share one label.
  std::vector<Request> groups;
  for (const auto& w : geometry_.path) {
    const QString text = QString::number(w.row + 1) + (w.gripperClosed ? tr(" closed") : tr(" open")) +
                         (w.reached ? QString() : tr(" (not reached)"));
    std::size_t g = 0;
    while (g < groups.size() && (groups[g].at - w.position).norm() > 0.01) ++g;
    if (g == groups.size()) groups.push_back({w.position, QString(), w.reached ? QColor(150, 225, 255) : QColor(170, 170, 176)});
    groups[g].text += (groups[g].text.isEmpty() ? QString() : QStringLiteral(" | ")) + text;
    if (w.flagged && groups[g].colour != QColor(255, 235, 59)) groups[g].colour = QColor(255, 90, 90);
    if (static_cast<int>(w.row) == highlightedRow_) groups[g].colour = QColor(255, 235, 59);
  }
  requests.insert(requests.end(), groups.begin(), groups.end());
  if (geometry_.workspace) requests.push_back({geometry_.workspace->max, tr("workspace"), QColor(255, 184, 51)});
  if (picked_)
    requests.push_back({*picked_,
                        QStringLiteral("[%1, %2, %3]").arg(picked_->x(), 0, 'f', 3).arg(picked_->y(), 0, 'f', 3).arg(picked_->z(), 0, 'f', 3),
                        Qt::white});
  const QFontMetrics fm(p.font());
  LabelLayout layout(QRectF(rect()), 8, 6, 2, 4);
  auto label = [&](const Request& r) {
    const auto px = scene_->project(r.at);
    if (!px) return;
    const QRectF box = layout.place(*px, QSizeF(fm.horizontalAdvance(r.text) + 8, fm.height() + 4));
    p.setPen(QPen(QColor(255, 255, 255, 120), 1));
    p.drawLine(*px, QPointF(std::clamp(px->x(), box.left(), box.right()), std::clamp(px->y(), box.top(), box.bottom())));
    p.setPen(Qt::NoPen);
    p.setBrush(QColor(0, 0, 0, 170));
    p.drawRoundedRect(box, 3, 3);
    p.setPen(r.colour);
    p.drawText(box, Qt::AlignCenter, r.text);
  };
  for (const Request& r : axes) label(r);
  QFont bold = p.font();
  bold.setBold(true);
  const QFontMetrics boldMetrics(bold);
  for (const MovedMark3D& m : moved_) {
    const auto a = widgetPosition(m.from), b = widgetPosition(m.to);
    const auto edge = widgetPosition(m.to + Eigen::Vector3d(0, 0, 0.04));
    if (!b) continue;
    const double r = edge ? std::clamp(std::hypot(edge->x() - b->x(), edge->y() - b->y()), 16.0, 60.0) : 16.0;
    layout.block(paintMovedMark(p, a, *b, r));
    const QSizeF size(boldMetrics.horizontalAdvance(m.label) + 8, boldMetrics.height() + 4);
    paintMovedLabel(p, layout.place(*b, size, r), m.label);
  }
  for (const Request& r : requests) label(r);
}

void SceneView::resizeEvent(QResizeEvent*) { dirty_ = true; }

void SceneView::mousePressEvent(QMouseEvent* e) {
  lastMouse_ = e->pos();
  dragButton_ = e->button();
}

QString SceneView::segmentTextAt(QPoint pos) const {
  constexpr double kGrabPx = 8;
  double bestD = kGrabPx;
  QString best;
  std::optional<Eigen::Vector3d> previous = geometry_.start;
  for (const auto& w : geometry_.path) {
    QPointF a, b;
    bool both = false;
    if (previous) {
      const auto pa = widgetPosition(*previous), pb = widgetPosition(w.position);
      if (pa && pb) a = pa.value(), b = pb.value(), both = true;
    }
    previous = w.position;
    if (!both) continue;
    const QPointF ab = b - a, ap = QPointF(pos) - a;
    const double len2 = QPointF::dotProduct(ab, ab);
    const double t = len2 > 0 ? std::clamp(QPointF::dotProduct(ap, ab) / len2, 0.0, 1.0) : 0.0;
    const QPointF nearest = a + t * ab;
    const double d = std::hypot(nearest.x() - pos.x(), nearest.y() - pos.y());
    if (d > bestD) continue;
    bestD = d;
    best = tr("Step %1: ").arg(w.row + 1) +
           (w.clearanceM ? tr("nearest obstacle %1").arg(QString::fromStdString(w.clearance))
                         : tr("no obstacle within the clearance"));
    if (w.flagged) best += QStringLiteral("\n") + QString::fromStdString(w.finding);
  }
  return best;
}

void SceneView::mouseMoveEvent(QMouseEvent* e) {
  if (!scene_) return;
  if (dragButton_ == Qt::NoButton) {
    // Hovering a path segment shows its clearance (the verifier's swept hand and held object).
    const QString text = segmentTextAt(e->pos());
    if (text.isEmpty()) QToolTip::hideText();
    else QToolTip::showText(e->globalPosition().toPoint(), text, this);
    return;
  }
  const QPoint d = e->pos() - lastMouse_;
  lastMouse_ = e->pos();
  buildPendingGeometry();  // a reset it asks for comes before the drag, not after
  if (dragButton_ == Qt::LeftButton && !(e->modifiers() & Qt::ShiftModifier)) scene_->orbit(-d.x() * 0.4, d.y() * 0.4);
  else scene_->pan(d.x(), d.y());
  dirty_ = true;
  update();
}

void SceneView::mouseReleaseEvent(QMouseEvent*) { dragButton_ = Qt::NoButton; }

int SceneView::markerAt(QPoint widgetPos) const {
  constexpr double kGrabPx = 12;
  int best = -1;
  double bestD = kGrabPx;
  for (const auto& m : geometry_.markers) {
    const auto at = widgetPosition(m.position);
    if (!at || m.objectIndex < 0) continue;
    const double d = std::hypot(at->x() - widgetPos.x(), at->y() - widgetPos.y());
    if (d <= bestD) bestD = d, best = m.objectIndex;
  }
  return best;
}

void SceneView::mouseDoubleClickEvent(QMouseEvent* e) {
  const int object = markerAt(e->pos());
  if (object >= 0) emit objectEditRequested(object);
  else pickAt(e->pos());
}

void SceneView::contextMenuEvent(QContextMenuEvent* e) {
  const int object = markerAt(e->pos());
  if (object < 0) return;
  QMenu menu(this);
  QAction* name = menu.addAction(tr("Name / fragile..."));
  if (menu.exec(e->globalPos()) == name) emit objectEditRequested(object);
}

void SceneView::wheelEvent(QWheelEvent* e) {
  if (!scene_) return;
  buildPendingGeometry();
  scene_->zoom(std::pow(1.15, e->angleDelta().y() / 120.0));
  dirty_ = true;
  update();
  e->accept();
}

void SceneView::keyPressEvent(QKeyEvent* e) {
  if (e->key() == Qt::Key_R) resetView();
  else QWidget::keyPressEvent(e);
}

ScenePanel::ScenePanel(SceneFacet& scene, const PlanFacet& plan, QWidget* parent)
    : ScenePanel(scene, plan, nullptr, parent) {}

ScenePanel::ScenePanel(SceneFacet& scene, const PlanFacet& plan, SettingsFacet& settings, QWidget* parent)
    : ScenePanel(scene, plan, &settings, parent) {}

ScenePanel::ScenePanel(SceneFacet& scene, const PlanFacet& plan, SettingsFacet* settings, QWidget* parent)
    : QWidget(parent), scene_(scene), plan_(plan), settings_(settings) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(2, 2, 2, 2);
  auto* bar = new QHBoxLayout;
  bar->addWidget(new QLabel(tr("Colour by"), this));
  coloring_ = new QComboBox(this);
  coloring_->setObjectName(QStringLiteral("cloudColoring"));
  coloring_->addItems({tr("RGB"), tr("Confidence"), tr("Height"), tr("Sensor")});
  coloring_->setItemData(3, tr("Which sensor gave each point: depth camera blue, LiDAR orange, densified around LiDAR "
                               "points yellow"), Qt::ToolTipRole);
  bar->addWidget(coloring_);
  auto* reset = new QToolButton(this);
  reset->setIcon(icon(QStringLiteral("reset_view")));
  reset->setText(tr("Reset view"));
  reset->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
  reset->setToolTip(tr("Frame the cloud, the markers and the path, seen the way the sensor looks (R)"));
  bar->addWidget(reset);
  workspace_ = new QToolButton(this);
  workspace_->setObjectName(QStringLiteral("editWorkspace"));
  workspace_->setText(tr("Workspace..."));
  workspace_->setToolTip(tr("The box the segmenter looks for objects in (amber in the view): edit it and perceive again"));
  workspace_->setVisible(settings_ != nullptr);
  bar->addWidget(workspace_);
  bar->addStretch(1);
  picked_ = new QLabel(this);
  bar->addWidget(picked_);
  layout->addLayout(bar);
  view_ = new SceneView(this);
  view_->setObjectName(QStringLiteral("sceneView"));
  layout->addWidget(view_, 1);

  connect(coloring_, &QComboBox::currentIndexChanged, this,
          [this](int i) { view_->setColoring(static_cast<document::CloudColoring>(std::clamp(i, 0, 3))); });
  connect(reset, &QToolButton::clicked, view_, &SceneView::resetView);
  connect(workspace_, &QToolButton::clicked, this, [this] { editWorkspace(); });
  connect(view_, &SceneView::objectEditRequested, this, [this](int object) { editObjectName(this, scene_, object); });
  connect(view_, &SceneView::pointPicked, this, [this](const Eigen::Vector3d& p) {
    picked_->setText(tr("picked [%1, %2, %3] (base)").arg(p.x(), 0, 'f', 3).arg(p.y(), 0, 'f', 3).arg(p.z(), 0, 'f', 3));
  });
  connect(&scene_, &SceneFacet::sceneChanged, this, [this](bool newFrame) {
    if (newFrame) {
      view_->clearPicked();
      picked_->clear();
    }
    follow(newFrame);
  });
  connect(&plan_, &PlanFacet::draftChanged, this, [this] { follow(false); });
  connect(&plan_, &PlanFacet::stepSelected, this, [this](int row) {
    const StepTrace t = plan_.trace(row);
    view_->setHighlight(t.target, row);
  });
  // The re-plan's moved objects, ringed, while it is reviewed and its run goes on.
  connect(&plan_, &PlanFacet::replanChanged, this, [this] {
    std::vector<MovedMark3D> marks;
    if (const ReplanReview* r = plan_.replanReview())
      for (const MovedObject& m : r->moved())
        marks.push_back({m.from, m.to, tr("%1 moved %2 cm").arg(QString::fromStdString(m.name)).arg(m.byM * 100, 0, 'f', 1)});
    view_->setMovedObjects(std::move(marks));
  });
  // The simulated arm as it moves, and the step it runs.
  connect(&plan_, &PlanFacet::armMoved, this, [this] {
    const auto state = plan_.armState();
    const auto scene = scene_.current();
    if (state && scene) view_->setArm(document::armGlyph(*state, scene->planScene()));
  });
  connect(&plan_, &PlanFacet::executionProgressed, this, [this](const robot::ExecutionEvent& e) {
    if (e.kind == robot::ExecutionEvent::Kind::StepStarted && e.step >= 0)
      view_->setCurrentStep(static_cast<std::size_t>(e.step));
    if (robot::isTerminal(e.kind)) view_->setCurrentStep(std::nullopt);
  });
  follow(true);
}

bool ScenePanel::editWorkspace(const std::function<void(WorkspaceDialog&)>& beforeExec) {
  if (!settings_) return false;
  const auto scene = scene_.current();
  WorkspaceDialog dialog(settings_->get().workspace,
                         scene ? scene->perception().segmentation.workspace : std::nullopt, this);
  if (beforeExec) beforeExec(dialog);
  if (dialog.exec() != QDialog::Accepted) return false;
  WorkbenchSettings s = settings_->get();
  if (s.workspace == dialog.text()) return false;
  s.workspace = dialog.text();
  settings_->set(s);  // the frame is perceived again with it (Workbench::setSettings)
  return true;
}

void ScenePanel::follow(bool resetCamera) {
  view_->requestGeometry(
      [this] {
        const auto scene = scene_.current();
        SceneView::Geometry g{document::sceneGeometry(scene.get(), &plan_.draft()),
                              scene ? scene->frame().cameraToBase : Eigen::Isometry3d::Identity()};
        // A segmenter that takes its objects from masks uses no box: the setting's is drawn.
        if (!g.geometry.workspace && settings_ && !settings_->get().workspace.empty())
          if (auto box = segmentation::parseWorkspace(settings_->get().workspace)) g.geometry.workspace = *box;
        return g;
      },
      resetCamera);
}

}  // namespace gw::ui
