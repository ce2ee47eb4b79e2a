// The labels and moved-object marks that the image view and the 3D view draw over their pictures
// (widgets/common/overlay.h): labels placed at one anchor never overlap one another while there
// is room and stay inside the view, a blocked rectangle (a moved object's ring) and a label's own
// clearance are kept free, a crowded view falls back to the first place without looping, and the
// moved mark paints its ring where it says it does.
#include "common/overlay.h"
#include "support/test_main.h"

#include <QImage>
#include <QPainter>
#include <QtTest/QtTest>

namespace overlay_gui_test {

using gw::ui::LabelLayout;

class OverlayTest : public QObject {
  Q_OBJECT

 private slots:
  void labels_at_one_anchor_do_not_overlap_and_stay_inside() {
    const QRectF view(0, 0, 800, 600);
    LabelLayout layout(view, 12, 12, 3, 6);
    std::vector<QRectF> boxes;
    for (int i = 0; i < 12; ++i) boxes.push_back(layout.place(QPointF(400, 300), QSizeF(140, 20)));
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      QVERIFY2(view.contains(boxes[i]), qPrintable(QString("label %1 leaves the view").arg(i)));
      for (std::size_t j = 0; j < i; ++j)
        QVERIFY2(!boxes[i].intersects(boxes[j]), qPrintable(QString("labels %1 and %2 overlap").arg(j).arg(i)));
    }
  }

  void a_blocked_ring_and_a_labels_clearance_stay_free() {
    const QRectF view(0, 0, 800, 600);
    LabelLayout layout(view, 8, 6, 2, 4);
    const QRectF ring(370, 270, 60, 60);
    layout.block(ring);
    const QRectF marker = layout.place(QPointF(400, 300), QSizeF(120, 18));  // anchored inside the ring
    QVERIFY(!marker.intersects(ring));
    LabelLayout alone(view, 8, 6, 2, 4);
    const double r = 40;
    const QRectF own = alone.place(QPointF(200, 200), QSizeF(160, 18), r);
    QVERIFY2(!own.intersects(QRectF(200 - r, 200 - r, 2 * r, 2 * r)), "the label covers its own ring");
  }

  void a_crowded_view_falls_back_to_the_first_place() {
    const QRectF view(0, 0, 100, 60);
    LabelLayout layout(view, 12, 12, 3, 6);
    layout.block(view);  // nowhere is free
    const QRectF box = layout.place(QPointF(50, 30), QSizeF(30, 10));
    QCOMPARE(box, QRectF(QPointF(50 + 12, 30 - 12 - 10), QSizeF(30, 10)));
  }

  void the_moved_mark_paints_its_ring_where_it_says() {
    QImage image(200, 200, QImage::Format_RGB32);
    image.fill(Qt::black);
    QPainter p(&image);
    const QRectF covered = gw::ui::paintMovedMark(p, QPointF(60, 100), QPointF(120, 100), 20);
    p.end();
    QVERIFY(covered.contains(QRectF(100, 80, 40, 40)));
    const QColor onRing = image.pixelColor(140, 100);  // the ring's right edge
    QVERIFY2(onRing.red() > 200 && onRing.green() > 80 && onRing.green() < 140 && onRing.blue() < 40,
             qPrintable(onRing.name()));
    QVERIFY2(image.pixelColor(60, 110).lightness() > 40, qPrintable(image.pixelColor(60, 110).name()));  // the ghost's fill
    QCOMPARE(image.pixelColor(60, 140), QColor(Qt::black));  // outside it
  }
};

GW_TEST_MAIN(OverlayTest)

}  // namespace overlay_gui_test

#include "overlay_gui_test.moc"
