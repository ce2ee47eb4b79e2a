#include "image/image_panel.h"

#include "image/object_name_dialog.h"
#include "session/loop_facet.h"
#include "session/plan_facet.h"
#include "session/scene_facet.h"

#include <QCheckBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QSlider>
#include <QToolButton>
#include <QVBoxLayout>

namespace gw::ui {

ImagePanel::ImagePanel(SceneFacet& scene, const LoopFacet& loop, const PlanFacet& plan, QWidget* parent)
    : QWidget(parent), scene_(scene), loop_(loop), plan_(plan) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(2, 2, 2, 2);
  auto* bar = new QHBoxLayout;
  heatmap_ = new QCheckBox(tr("Heatmap"), this);
  heatmap_->setObjectName(QStringLiteral("heatmapToggle"));
  heatmap_->setToolTip(tr("Measurement confidence C of each pixel's 3D point (the colour bar on the right)"));
  opacityLabel_ = new QLabel(tr("Opacity"), this);
  opacity_ = new QSlider(Qt::Horizontal, this);
  opacityLabel_->setBuddy(opacity_);
  opacity_->setObjectName(QStringLiteral("heatmapOpacity"));
  opacity_->setRange(0, 100);
  opacity_->setValue(60);
  opacity_->setMaximumWidth(90);
  opacity_->setToolTip(tr("Heatmap opacity"));
  masks_ = new QCheckBox(tr("Masks"), this);
  masks_->setChecked(true);
  markers_ = new QCheckBox(tr("Markers"), this);
  markers_->setChecked(true);
  depth_ = new QCheckBox(tr("Depth points"), this);
  depth_->setToolTip(tr("LiDAR points (or sampled depth pixels) coloured by depth"));
  noDepth_ = new QCheckBox(tr("No depth"), this);
  noDepth_->setObjectName(QStringLiteral("noDepthToggle"));
  noDepth_->setChecked(true);
  noDepth_->setToolTip(tr("Grey out the pixels without a 3D point (a recording's own colour there, often red, "
                          "says nothing)"));
  sensors_ = new QCheckBox(tr("Sensor"), this);
  sensors_->setObjectName(QStringLiteral("sensorToggle"));
  sensors_->setToolTip(tr("Which sensor each pixel's point came from: depth camera, LiDAR, or densified around LiDAR "
                          "points (RGB-D + LiDAR frames)"));
  rois_ = new QCheckBox(tr("ROI"), this);
  rois_->setObjectName(QStringLiteral("roiToggle"));
  rois_->setChecked(true);
  auto* fit = new QToolButton(this);
  fit->setText(tr("Fit"));
  fit->setToolTip(tr("Fit the image to the view (double-click does the same)"));
  for (QWidget* w : std::initializer_list<QWidget*>{heatmap_, opacityLabel_, opacity_, masks_, markers_, depth_, noDepth_,
                                                             sensors_, rois_, fit})
    bar->addWidget(w);
  bar->addStretch(1);
  layout->addLayout(bar);
  view_ = new ImageView(this);
  view_->setObjectName(QStringLiteral("imageView"));
  layout->addWidget(view_, 1);
  readout_ = new QLabel(this);
  readout_->setObjectName(QStringLiteral("hoverReadout"));
  readout_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  // Two lines, wrapped, and never asking for more width than the dock has: a long readout
  // (camera, base, C, H1..H4, the object) must not make the dock jump as the mouse moves.
  readout_->setWordWrap(true);
  readout_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Fixed);
  readout_->setFixedHeight(2 * readout_->fontMetrics().lineSpacing() + 6);
  readout_->setAlignment(Qt::AlignLeft | Qt::AlignTop);
  layout->addWidget(readout_);

  for (QCheckBox* box : {heatmap_, masks_, markers_, depth_, rois_, noDepth_, sensors_})
    connect(box, &QCheckBox::toggled, this, &ImagePanel::applyLayers);
  connect(opacity_, &QSlider::valueChanged, this, &ImagePanel::applyLayers);
  connect(fit, &QToolButton::clicked, view_, &ImageView::fitToWindow);
  connect(view_, &ImageView::hovered, this,
          [this](const document::PixelReadout& r) { showReadout(QString::fromStdString(r.text())); });
  connect(view_, &ImageView::markerMoved, this,
          [this](int object, QPoint px) { (void)scene_.moveMarker(object, px); });  // errors: message()
  connect(view_, &ImageView::objectEditRequested, this, [this](int object) { editObjectName(this, scene_, object); });
  connect(&scene_, &SceneFacet::sceneChanged, this, &ImagePanel::followScene);
  connect(&loop_, &LoopFacet::loopFinished, this, &ImagePanel::followScene);
  connect(&plan_, &PlanFacet::stepSelected, this, &ImagePanel::followSelection);
  connect(&plan_, &PlanFacet::replanChanged, this, &ImagePanel::followReplan);
  applyLayers();
  followScene();
  showReadout(QString());
}

QString ImagePanel::readoutText() const { return readout_->property("readout").toString(); }

// The readout, or (greyed) what hovering shows when the mouse is not over the image.
void ImagePanel::showReadout(const QString& text) {
  readout_->setProperty("readout", text);
  if (text.isEmpty()) {
    readout_->setStyleSheet(QStringLiteral("color: palette(mid);"));
    readout_->setText(tr("Hover the image: pixel, 3D point (camera and base), C and H1-H4, object"));
  } else {
    readout_->setStyleSheet(QString());
    readout_->setText(text);
  }
}

void ImagePanel::applyLayers() {
  ImageLayers l;
  l.heatmap = heatmap_->isChecked();
  l.heatmapOpacity = opacity_->value() / 100.0;
  l.masks = masks_->isChecked();
  l.markers = markers_->isChecked();
  l.depthPoints = depth_->isChecked();
  l.rois = rois_->isChecked();
  l.noDepth = noDepth_->isChecked();
  l.sensors = sensors_->isChecked();
  opacity_->setEnabled(l.heatmap);
  opacityLabel_->setEnabled(l.heatmap);
  view_->setLayers(l);
}

void ImagePanel::followScene() {
  view_->setScene(scene_.current());
  std::vector<loop::RoiPoint> rois;
  if (const auto& outcome = loop_.outcome())
    for (const auto& it : outcome->iterations)
      if (it.roi) rois.push_back(*it.roi);
  // The toggle says how many there are: a run of the direct strategy asks for none.
  rois_->setText(tr("ROI (%1)").arg(rois.size()));
  rois_->setEnabled(!rois.empty());
  rois_->setToolTip(rois.empty() ? tr("No region of interest in this run: the iterative strategy's model asks for "
                                      "them (dashed cyan circles, the measured point crossed)")
                                 : tr("The regions of interest the model asked about: dashed cyan circles, the "
                                      "measured point crossed"));
  view_->setRegionsOfInterest(std::move(rois));
}

// Marked while the re-plan is under review and its run goes on; its old place is where the
// approved scene's marker showed in the same camera's image.
void ImagePanel::followReplan() {
  std::vector<MovedMark> marks;
  if (const ReplanReview* r = plan_.replanReview())
    for (const MovedObject& m : r->moved())
      marks.push_back({QPointF(m.fromPx.x(), m.fromPx.y()), QPointF(m.toPx.x(), m.toPx.y()),
                       tr("%1 moved %2 cm").arg(QString::fromStdString(m.name)).arg(m.byM * 100, 0, 'f', 1)});
  view_->setMovedObjects(std::move(marks));
}

void ImagePanel::followSelection(int row) { view_->setHighlightedObject(plan_.trace(row).objectIndex); }

}  // namespace gw::ui
