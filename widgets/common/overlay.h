// What the image view and the 3D view draw over their pictures alike: labels placed where they
// cover no label (and no ring) placed before, and the mark of an object the cell moved (a dashed
// ghost where it was, an arrow, a ring where it is now).
#pragma once

#include <QColor>
#include <QPointF>
#include <QRectF>
#include <QSizeF>

#include <optional>
#include <vector>

class QPainter;

namespace gw::ui {

// Places labels one by one, each in the first of its candidate places that stays inside the view
// and overlaps nothing placed or blocked before: beside its anchor up-right, down-right, up-left,
// down-left, in rings moving away from it; the first candidate when none is free.
class LabelLayout {
 public:
  // `gap`: the horizontal distance from the anchor; `firstRing`: the first ring's vertical one;
  // `ringGap`: between rings; `rings`: how many are tried.
  LabelLayout(QRectF bounds, double gap, double firstRing, double ringGap, int rings);
  // Keeps labels off this rectangle (a ring, a legend).
  void block(const QRectF& r) { placed_.push_back(r); }
  // The place of a label of `size` for `anchor`, kept clear of a circle of `clearance` pixels
  // around it (a ring the label belongs to); remembered for the labels after it.
  QRectF place(QPointF anchor, QSizeF size, double clearance = 0);

 private:
  QRectF bounds_;
  double gap_, firstRing_, ringGap_;
  int rings_;
  std::vector<QRectF> placed_;
};

// A moved object's mark: the dashed ghost circle at `from` (when known), the ring of radius `r`
// at `to`, the arrow from one to the other over both. Returns the rectangle the ring covers.
QRectF paintMovedMark(QPainter& p, std::optional<QPointF> from, QPointF to, double r);

// The orange label of a moved object ("headphone moved 5.0 cm"), bold, in `box`.
void paintMovedLabel(QPainter& p, const QRectF& box, const QString& text);

inline const QColor kMovedColour(255, 109, 0);

}  // namespace gw::ui
