#include "common/overlay.h"

#include <QPainter>
#include <QPen>
#include <QPolygonF>
#include <QString>

#include <algorithm>
#include <cmath>

namespace gw::ui {

LabelLayout::LabelLayout(QRectF bounds, double gap, double firstRing, double ringGap, int rings)
    : bounds_(bounds), gap_(gap), firstRing_(firstRing), ringGap_(ringGap), rings_(rings) {}

QRectF LabelLayout::place(QPointF anchor, QSizeF size, double clearance) {
  const double dx = gap_ + clearance;
  QRectF first;
  for (int ring = 0; ring < rings_; ++ring) {
    const double dy = firstRing_ + clearance * 0.5 + ring * (size.height() + ringGap_);
    for (const QPointF& d : {QPointF(dx, -dy - size.height()), QPointF(dx, dy), QPointF(-dx - size.width(), -dy - size.height()),
                             QPointF(-dx - size.width(), dy)}) {
      const QRectF box(anchor + d, size);
      if (first.isNull()) first = box;
      if (bounds_.contains(box) &&
          std::none_of(placed_.begin(), placed_.end(), [&](const QRectF& o) { return o.intersects(box); })) {
        placed_.push_back(box);
        return box;
      }
    }
  }
  placed_.push_back(first);
  return first;
}

QRectF paintMovedMark(QPainter& p, std::optional<QPointF> from, QPointF to, double r) {
  p.save();
  p.setRenderHint(QPainter::Antialiasing);
  if (from) {
    p.setBrush(QColor(255, 255, 255, 70));
    p.setPen(QPen(QColor(236, 239, 241), 2, Qt::DashLine));
    p.drawEllipse(*from, r, r);
  }
  p.setBrush(Qt::NoBrush);
  p.setPen(QPen(QColor(0, 0, 0, 160), 6));
  p.drawEllipse(to, r, r);
  p.setPen(QPen(kMovedColour, 4));
  p.drawEllipse(to, r, r);
  if (from) {  // the arrow from the old place's centre to the new one's, over both circles
    const QPointF d = to - *from;
    const double len = std::hypot(d.x(), d.y());
    if (len > 3) {
      const QPointF u = d / len, n(-u.y(), u.x());
      const double head = std::min(12.0, len * 0.6);
      p.setPen(QPen(QColor(0, 0, 0, 160), 5, Qt::SolidLine, Qt::RoundCap));
      p.drawLine(*from, to - u * head);
      p.setPen(QPen(Qt::white, 2.5, Qt::SolidLine, Qt::RoundCap));
      p.drawLine(*from, to - u * head);
      p.setPen(QPen(QColor(0, 0, 0, 160), 1));
      p.setBrush(Qt::white);
      p.drawPolygon(QPolygonF({to, to - u * head + n * head * 0.6, to - u * head - n * head * 0.6}));
    }
  }
  p.restore();
  return QRectF(to - QPointF(r + 3, r + 3), QSizeF(2 * r + 6, 2 * r + 6));
}

void paintMovedLabel(QPainter& p, const QRectF& box, const QString& text) {
  p.save();
  QFont f = p.font();
  f.setBold(true);
  p.setFont(f);
  p.fillRect(box, QColor(kMovedColour.red(), kMovedColour.green(), kMovedColour.blue(), 220));
  p.setPen(Qt::white);
  p.drawText(box, Qt::AlignCenter, text);
  p.restore();
}

}  // namespace gw::ui
