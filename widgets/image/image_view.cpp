#include "image/image_view.h"

#include "common/colormap.h"
#include "common/overlay.h"
#include "document/scene_geometry.h"
#include "projection/fusion.h"

#include <QContextMenuEvent>
#include <QMenu>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QPolygonF>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>
#include <vector>

namespace gw::ui {
namespace {

constexpr double kMarkerGrabPx = 12;  // widget pixels
constexpr double kMinZoom = 0.05, kMaxZoom = 40;

}  // namespace

QColor maskColor(int label) {
  static const QColor palette[] = {QColor(230, 25, 75),  QColor(60, 180, 75),  QColor(0, 130, 200),
                                   QColor(245, 130, 48), QColor(145, 30, 180), QColor(70, 240, 240),
                                   QColor(240, 50, 230), QColor(210, 245, 60), QColor(250, 190, 212),
                                   QColor(0, 128, 128)};
  return palette[static_cast<std::size_t>(std::max(0, label - 1)) % (sizeof palette / sizeof palette[0])];
}

QImage confidenceOverlay(const document::SceneState& scene) {
  // The scale sampled finely enough that a neighbouring entry differs by at most one level.
  constexpr int kSteps = 4096;
  static const std::vector<QRgb> table = [] {
    std::vector<QRgb> t(kSteps + 1);
    for (int i = 0; i <= kSteps; ++i) t[std::size_t(i)] = scaleColor(double(i) / kSteps).rgb();
    return t;
  }();
  const cv::Mat& c = scene.perception().confidence.confidence;
  const Frame& f = scene.frame();
  QImage out(f.width(), f.height(), QImage::Format_ARGB32);
  out.fill(Qt::transparent);
  if (c.empty() || c.rows != f.height() || c.cols != f.width()) return out;
  for (int v = 0; v < c.rows; ++v) {
    auto* line = reinterpret_cast<QRgb*>(out.scanLine(v));
    const double* row = c.ptr<double>(v);
    for (int u = 0; u < c.cols; ++u)
      if (std::isfinite(row[u])) line[u] = table[std::size_t(std::lround(std::clamp(row[u], 0.0, 1.0) * kSteps))];
  }
  return out;
}

QImage maskOverlay(const document::SceneState& scene) {
  const cv::Mat& labels = scene.perception().segmentation.labels;
  const Frame& f = scene.frame();
  QImage out(f.width(), f.height(), QImage::Format_ARGB32);
  out.fill(Qt::transparent);
  if (labels.empty() || labels.rows != f.height() || labels.cols != f.width()) return out;
  for (int v = 0; v < labels.rows; ++v) {
    auto* line = reinterpret_cast<QRgb*>(out.scanLine(v));
    const int* row = labels.ptr<int>(v);
    for (int u = 0; u < labels.cols; ++u) {
      if (row[u] <= 0) continue;
      // The mask's border is drawn solid so that its outline reads under any fill opacity.
      const bool edge = u == 0 || v == 0 || u + 1 == labels.cols || v + 1 == labels.rows ||
                        row[u - 1] != row[u] || row[u + 1] != row[u] ||
                        labels.at<int>(v - 1, u) != row[u] || labels.at<int>(v + 1, u) != row[u];
      QColor c = maskColor(row[u]);
      c.setAlpha(edge ? 255 : 90);
      line[u] = c.rgba();
    }
  }
  return out;
}

const QColor kNoDepthColour(128, 134, 146);

QImage noDepthOverlay(const document::SceneState& scene, int* count) {
  const Frame& f = scene.frame();
  QImage out(f.width(), f.height(), QImage::Format_ARGB32);
  out.fill(Qt::transparent);
  int n = 0;
  if (!f.fromLidar()) {
    QColor fill = kNoDepthColour, hatch = kNoDepthColour.lighter(135);
    fill.setAlpha(240);  // a hint of the recording's own colour shows through
    hatch.setAlpha(245);
    for (int v = 0; v < f.height(); ++v) {
      auto* line = reinterpret_cast<QRgb*>(out.scanLine(v));
      for (int u = 0; u < f.width(); ++u)
        if (!f.hasPoint(u, v)) {
          line[u] = ((u + v) % 8 < 2 ? hatch : fill).rgba();
          ++n;
        }
    }
  }
  if (count) *count = n;
  return out;
}

QImage sensorOverlay(const document::SceneState& scene, std::array<int, 4>* counts) {
  const Frame& f = scene.frame();
  QImage out(f.width(), f.height(), QImage::Format_ARGB32);
  out.fill(Qt::transparent);
  std::array<int, 4> n{};
  const cv::Mat sensors = projection::sensorMap(f);
  std::array<QRgb, 4> colours{};
  for (std::uint8_t s = 0; s < 4; ++s) {
    const auto c = document::sensorColour(s);
    colours[s] = qRgba(c[0], c[1], c[2], s == std::uint8_t(projection::PointSensor::DepthCamera) ? 110 : 255);
  }
  for (int v = 0; v < f.height(); ++v) {
    auto* line = reinterpret_cast<QRgb*>(out.scanLine(v));
    const std::uint8_t* s = sensors.ptr<std::uint8_t>(v);
    for (int u = 0; u < f.width(); ++u) {
      ++n[s[u] & 3];
      if (s[u] != 0) line[u] = colours[s[u] & 3];
    }
  }
  if (counts) *counts = n;
  return out;
}

QImage depthOverlay(const document::SceneState& scene, int strideForOrganized, std::pair<double, double>* range) {
  const Frame& f = scene.frame();
  QImage out(f.width(), f.height(), QImage::Format_ARGB32);
  out.fill(Qt::transparent);
  const bool lidar = f.fromLidar() && !f.lidarIndex.empty();
  const int stride = lidar ? 1 : std::max(1, strideForOrganized);
  double lo = INFINITY, hi = -INFINITY;
  for (int v = 0; v < f.height(); v += stride)
    for (int u = 0; u < f.width(); u += stride)
      if (f.hasPoint(u, v) && (!lidar || f.lidarIndex.at<int>(v, u) >= 0)) {
        lo = std::min(lo, f.pointCamera(u, v).z());
        hi = std::max(hi, f.pointCamera(u, v).z());
      }
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  if (!(hi > lo)) hi = lo + 1;
  if (range) *range = {lo, hi};
  for (int v = 0; v < f.height(); v += stride)
    for (int u = 0; u < f.width(); u += stride) {
      if (!f.hasPoint(u, v) || (lidar && f.lidarIndex.at<int>(v, u) < 0)) continue;
      const QRgb c = scaleColor((f.pointCamera(u, v).z() - lo) / (hi - lo)).rgb();
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const int x = u + du, y = v + dv;
          if (x >= 0 && y >= 0 && x < f.width() && y < f.height()) out.setPixel(x, y, c);
        }
    }
  return out;
}

ImageView::ImageView(QWidget* parent) : QWidget(parent) {
  setMouseTracking(true);
  setMinimumSize(160, 120);
  setFocusPolicy(Qt::ClickFocus);
  setAttribute(Qt::WA_OpaquePaintEvent);
}

void ImageView::setScene(std::shared_ptr<const document::SceneState> scene) {
  const bool sizeChanged = !scene_ || !scene ||
                           scene->frame().width() != scene_->frame().width() ||
                           scene->frame().height() != scene_->frame().height();
  scene_ = std::move(scene);
  rebuildLayers();
  if (sizeChanged || !userZoomed_) fitToWindow();
  update();
}

void ImageView::rebuildLayers() {
  if (!scene_) {
    base_ = heat_ = masks_ = depth_ = noDepth_ = sensors_ = QImage();
    return;
  }
  base_ = toQImage(scene_->frame().bgr);
  heatStale_ = masksStale_ = depthStale_ = noDepthStale_ = sensorsStale_ = true;
}

void ImageView::makeShownLayers() {
  if (!scene_) return;
  if (layers_.heatmap && heatStale_) heat_ = confidenceOverlay(*scene_), heatStale_ = false;
  if (layers_.masks && masksStale_) masks_ = maskOverlay(*scene_), masksStale_ = false;
  if (layers_.depthPoints && depthStale_) depth_ = depthOverlay(*scene_, 6, &depthRange_), depthStale_ = false;
  if (layers_.noDepth && noDepthStale_) noDepth_ = noDepthOverlay(*scene_, &noDepthPixels_), noDepthStale_ = false;
  if (layers_.sensors && sensorsStale_) sensors_ = sensorOverlay(*scene_, &sensorPixels_), sensorsStale_ = false;
}

void ImageView::setLayers(const ImageLayers& layers) {
  layers_ = layers;
  layers_.heatmapOpacity = std::clamp(layers_.heatmapOpacity, 0.0, 1.0);
  update();
}

void ImageView::setRegionsOfInterest(std::vector<loop::RoiPoint> rois) {
  rois_ = std::move(rois);
  update();
}

void ImageView::setHighlightedObject(int objectIndex) {
  highlighted_ = objectIndex;
  update();
}

void ImageView::fitToWindow() {
  userZoomed_ = false;
  if (base_.isNull()) return;
  scale_ = std::min(width() / static_cast<double>(base_.width()), height() / static_cast<double>(base_.height()));
  scale_ = std::clamp(scale_, kMinZoom, kMaxZoom);
  offset_ = QPointF((width() - base_.width() * scale_) / 2, (height() - base_.height() * scale_) / 2);
  update();
}

void ImageView::zoomBy(double factor, QPointF at) {
  const QPointF image = toImage(at);
  scale_ = std::clamp(scale_ * factor, kMinZoom, kMaxZoom);
  offset_ = at - image * scale_;
  userZoomed_ = true;
  update();
}

QPointF ImageView::toImage(QPointF w) const { return (w - offset_) / scale_; }
QPointF ImageView::toWidget(QPointF i) const { return i * scale_ + offset_; }

void ImageView::resizeEvent(QResizeEvent*) {
  if (!userZoomed_) fitToWindow();
}

void ImageView::setMovedObjects(std::vector<MovedMark> moved) {
  moved_ = std::move(moved);
  update();
}

void ImageView::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), QColor(40, 40, 44));
  if (base_.isNull()) {
    p.setPen(QColor(200, 200, 200));
    p.drawText(rect(), Qt::AlignCenter, tr("Open a scene, a PCD, an RGB-D pair or a KITTI frame\n(File > Open, or drop it here)"));
    return;
  }
  makeShownLayers();
  const QRectF target(offset_, QSizeF(base_.width() * scale_, base_.height() * scale_));
  p.setRenderHint(QPainter::SmoothPixmapTransform, scale_ < 1);
  p.drawImage(target, base_);
  if (layers_.noDepth && !noDepth_.isNull()) p.drawImage(target, noDepth_);
  if (layers_.heatmap) {
    p.setOpacity(layers_.heatmapOpacity);
    p.drawImage(target, heat_);
    p.setOpacity(1);
  }
  if (layers_.masks) p.drawImage(target, masks_);
  if (layers_.sensors && !sensors_.isNull()) p.drawImage(target, sensors_);
  if (layers_.depthPoints && !depth_.isNull()) p.drawImage(target, depth_);
  p.setRenderHint(QPainter::Antialiasing);
  if (layers_.rois) paintRois(p);
  paintMarkers(p);
  if (layers_.heatmap) paintColourBar(p);
  paintLegend(p);
}

// Bottom left: what the no-depth grey means, and the depth points' colours in metres.
void ImageView::paintLegend(QPainter& p) const {
  const bool noDepth = layers_.noDepth && noDepthPixels_ > 0;
  const bool depth = layers_.depthPoints && !depth_.isNull();
  const bool sensors = layers_.sensors && !sensors_.isNull();
  // The sensors present in the frame, each a swatch and a name.
  std::vector<std::pair<QColor, QString>> sensorRows;
  if (sensors) {
    const std::pair<projection::PointSensor, QString> names[] = {
        {projection::PointSensor::DepthCamera, tr("depth camera")},
        {projection::PointSensor::Lidar, tr("LiDAR")},
        {projection::PointSensor::LidarDensified, tr("densified around LiDAR points")}};
    for (const auto& [sensor, name] : names) {
      if (sensorPixels_[static_cast<size_t>(sensor)] == 0) continue;
      const auto c = document::sensorColour(static_cast<std::uint8_t>(sensor));
      sensorRows.emplace_back(QColor(c[0], c[1], c[2]), name);
    }
  }
  if (!noDepth && !depth && sensorRows.empty()) return;
  const QFontMetrics fm(font());
  const int line = fm.height() + 4, barW = 90;
  const QString near = tr("%1 m").arg(depthRange_.first, 0, 'f', 2), far = tr("%1 m").arg(depthRange_.second, 0, 'f', 2);
  const QString depthTitle = tr("depth points");
  const QString noDepthText = tr("no depth (no 3D point)");
  int w = 0;
  if (noDepth) w = std::max(w, 18 + fm.horizontalAdvance(noDepthText));
  if (depth) w = std::max({w, fm.horizontalAdvance(depthTitle), fm.horizontalAdvance(near) + barW + fm.horizontalAdvance(far) + 12});
  for (const auto& row : sensorRows) w = std::max(w, 18 + fm.horizontalAdvance(row.second));
  const int h = (noDepth ? line : 0) + (depth ? 2 * line : 0) + line * static_cast<int>(sensorRows.size());
  QRect box(8, height() - h - 14, w + 20, h + 6);
  p.save();
  p.setRenderHint(QPainter::Antialiasing, false);
  p.fillRect(box, QColor(0, 0, 0, 160));
  p.setPen(Qt::white);
  int y = box.top() + 3;
  if (noDepth) {
    const QRect swatch(box.left() + 6, y + (line - 12) / 2, 12, 12);
    p.fillRect(swatch, kNoDepthColour);
    p.setPen(kNoDepthColour.lighter(135));
    p.drawLine(swatch.bottomLeft() + QPoint(3, 0), swatch.topLeft() + QPoint(3 + 11, 0));
    p.setPen(Qt::white);
    p.drawText(QRect(swatch.right() + 6, y, w, line), Qt::AlignLeft | Qt::AlignVCenter, noDepthText);
    y += line;
  }
  for (const auto& [colour, name] : sensorRows) {
    const QRect swatch(box.left() + 6, y + (line - 12) / 2, 12, 12);
    p.fillRect(swatch, colour);
    p.drawText(QRect(swatch.right() + 6, y, w, line), Qt::AlignLeft | Qt::AlignVCenter, name);
    y += line;
  }
  if (depth) {
    p.drawText(QRect(box.left() + 6, y, w, line), Qt::AlignLeft | Qt::AlignVCenter, depthTitle);
    y += line;
    int x = box.left() + 6;
    p.drawText(QRect(x, y, fm.horizontalAdvance(near), line), Qt::AlignLeft | Qt::AlignVCenter, near);
    x += fm.horizontalAdvance(near) + 6;
    for (int i = 0; i < barW; ++i) p.fillRect(QRect(x + i, y + 3, 1, line - 6), scaleColor(double(i) / (barW - 1)));
    x += barW + 6;
    p.drawText(QRect(x, y, fm.horizontalAdvance(far), line), Qt::AlignLeft | Qt::AlignVCenter, far);
  }
  p.restore();
}

// Each moved object first (its old place a dashed ghost circle, an arrow to where it is now, a
// ring there, and its name with how far it moved), its ring kept clear of the labels after it;
// then the markers (when shown), each label where it overlaps none placed before.
void ImageView::paintMarkers(QPainter& p) const {
  LabelLayout layout(QRectF(rect()), 12, 12, 3, 6);
  QFont bold = font();
  bold.setBold(true);
  const QFontMetricsF boldMetrics(bold);
  for (const MovedMark& m : moved_) {
    const QPointF a = toWidget(m.from), b = toWidget(m.to);
    const double r = std::max(16.0, 24 * scale_);
    layout.block(paintMovedMark(p, a, b, r));
    const QSizeF size(boldMetrics.horizontalAdvance(m.label) + 8, boldMetrics.height() + 4);
    paintMovedLabel(p, layout.place(b, size, r), m.label);
  }
  if (!layers_.markers) return;
  const QFontMetricsF fm(font());
  const auto& markers = scene_->markers();
  for (std::size_t i = 0; i < markers.size(); ++i) {
    const markers::ObjectMarker& m = markers[i];
    if (!m.hasMarker()) continue;
    const bool dragged = dragging_ == static_cast<int>(i);
    const QPointF at = toWidget(dragged ? dragImagePos_ : QPointF(m.marker().px.x, m.marker().px.y));
    const bool highlight = highlighted_ == static_cast<int>(i);
    if (highlight) {
      p.setPen(QPen(QColor(255, 235, 59), 3));
      p.setBrush(Qt::NoBrush);
      p.drawEllipse(at, 14, 14);
    }
    p.setPen(QPen(Qt::white, 2));
    p.setBrush(m.operatorCorrected ? QColor(255, 152, 0) : QColor(229, 20, 20));
    p.drawEllipse(at, 6, 6);
    const QString label = QString::fromStdString(markers::markerLabel(m)) + (m.operatorCorrected ? tr(" (operator)") : QString());
    const QSizeF size(fm.horizontalAdvance(label) + 10, fm.height() + 6);
    const QRectF box = layout.place(at, size);
    p.setPen(QPen(QColor(255, 255, 255, 200), 1));
    p.drawLine(at, box.center().x() < at.x() ? box.topRight() + QPointF(0, size.height() / 2)
                                             : box.topLeft() + QPointF(0, size.height() / 2));
    p.setBrush(QColor(0, 0, 0, 170));
    p.setPen(highlight ? QPen(QColor(255, 235, 59), 2) : QPen(QColor(229, 20, 20), 1));
    p.drawRoundedRect(box, 3, 3);
    p.setPen(Qt::white);
    p.drawText(box, Qt::AlignCenter, label);
  }
}

void ImageView::paintRois(QPainter& p) const {
  for (std::size_t i = 0; i < rois_.size(); ++i) {
    const loop::RoiPoint& r = rois_[i];
    const QPointF c = toWidget(QPointF(r.requestedPx.x(), r.requestedPx.y()));
    const double radius = std::max(4.0, r.radiusPx * scale_);
    p.setBrush(Qt::NoBrush);
    p.setPen(QPen(QColor(0, 229, 255), 2, Qt::DashLine));
    p.drawEllipse(c, radius, radius);
    p.drawText(c + QPointF(radius + 3, -3), tr("ROI %1").arg(i + 1));
    if (r.measured) {
      const QPointF m = toWidget(QPointF(r.px.x(), r.px.y()));
      p.setPen(QPen(QColor(0, 229, 255), 2));
      p.drawLine(m - QPointF(6, 0), m + QPointF(6, 0));
      p.drawLine(m - QPointF(0, 6), m + QPointF(0, 6));
    }
  }
}

void ImageView::paintColourBar(QPainter& p) const {
  const int barH = std::max(40, height() / 2), barW = 14;
  const QRect bar(width() - barW - 34, (height() - barH) / 2, barW, barH);
  p.fillRect(bar.adjusted(-4, -10, 32, 10), QColor(0, 0, 0, 150));
  p.drawImage(bar, colourBar(barW, barH));
  p.setPen(Qt::white);
  for (double t : {0.0, 0.5, 1.0}) {
    const int y = bar.bottom() - static_cast<int>(t * (barH - 1));
    p.drawText(QPointF(bar.right() + 4, y + 4), QString::number(t, 'g', 2));
  }
  p.drawText(QPointF(bar.left() - 2, bar.top() - 2), QStringLiteral("C"));
}

void ImageView::wheelEvent(QWheelEvent* e) {
  const double steps = e->angleDelta().y() / 120.0;
  if (steps != 0) zoomBy(std::pow(1.2, steps), e->position());
  e->accept();
}

int ImageView::markerAt(QPointF widgetPos) const {
  if (!scene_ || !layers_.markers) return -1;
  const QPointF img = toImage(widgetPos);
  return scene_->markerNear(cv::Point2d(img.x(), img.y()), kMarkerGrabPx / scale_);
}

void ImageView::mousePressEvent(QMouseEvent* e) {
  lastMouse_ = e->position();
  pressPos_ = e->position();
  if (e->button() == Qt::LeftButton) {
    dragging_ = markerAt(e->position());
    if (dragging_ >= 0) {
      dragImagePos_ = toImage(e->position());
      setCursor(Qt::ClosedHandCursor);
      return;
    }
  }
  panning_ = true;
  setCursor(Qt::SizeAllCursor);
}

void ImageView::mouseMoveEvent(QMouseEvent* e) {
  if (panning_) {
    offset_ += e->position() - lastMouse_;
    userZoomed_ = true;
    update();
  } else if (dragging_ >= 0) {
    dragImagePos_ = toImage(e->position());
    update();
  }
  lastMouse_ = e->position();
  if (scene_) {
    const QPointF img = toImage(e->position());
    emit hovered(scene_->readout(static_cast<int>(std::floor(img.x() + 0.5)), static_cast<int>(std::floor(img.y() + 0.5))));
  }
}

void ImageView::leaveEvent(QEvent* e) {
  emit hovered(document::PixelReadout{});  // outside: an empty readout
  QWidget::leaveEvent(e);
}

void ImageView::mouseReleaseEvent(QMouseEvent* e) {
  unsetCursor();
  panning_ = false;
  if (dragging_ < 0) return;
  const int object = dragging_;
  dragging_ = -1;
  const QPointF img = toImage(e->position());
  update();
  const QPointF moved = e->position() - pressPos_;
  if (std::abs(moved.x()) + std::abs(moved.y()) < 3) return;  // a click, or half a double click
  emit markerMoved(object, QPoint(static_cast<int>(std::lround(img.x())), static_cast<int>(std::lround(img.y()))));
}

void ImageView::mouseDoubleClickEvent(QMouseEvent* e) {
  const int object = markerAt(e->position());
  if (object >= 0) emit objectEditRequested(object);
  else fitToWindow();
}

void ImageView::contextMenuEvent(QContextMenuEvent* e) {
  const int object = markerAt(e->pos());
  if (object < 0) return;
  QMenu menu(this);
  const auto& info = scene_->markers()[static_cast<std::size_t>(object)].object;
  QAction* name = menu.addAction(tr("Name / fragile: %1...").arg(QString::fromStdString(info.name)));
  if (menu.exec(e->globalPos()) == name) emit objectEditRequested(object);
}

}  // namespace gw::ui
