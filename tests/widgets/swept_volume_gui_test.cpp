// The 3D view's geometry checks: a colliding motion shows the hand's swept volume in red (the
// palm and finger boxes of plan/gripper.h along the motion), and hovering a path segment tells
// its step and the clearance the verifier swept (issue 21). Renders under Xvfb; the picture is
// kept as tmp/swept_volume_gui_test/swept.png.
#include "plan/gripper.h"
#include "scene3d/scene_view.h"
#include "support/scratch.h"
#include "support/test_main.h"

#include <QApplication>
#include <QtTest/QtTest>

namespace swept_volume_gui_test {

using namespace gw;

namespace {

const QString kTmp = QString::fromUtf8(gw::test::scratchDir());

document::SceneGeometry twoSegments(bool swept) {
  document::SceneGeometry g;
  g.start = Eigen::Vector3d(0.40, 0.10, 0.30);
  document::Waypoint a;
  a.position = {0.40, 0.40, 0.30};
  a.row = 0;
  a.clearanceM = 0.062;
  a.clearance = "0.06 m: gripper's palm to mug";
  document::Waypoint b;
  b.position = {0.70, 0.40, 0.30};
  b.row = 1;
  b.flagged = true;
  b.finding = "step 2: the gripper's palm hits stand at [0.55, 0.40, 0.31]";
  b.clearanceM = 0.0;
  b.clearance = "0.00 m: gripper's palm to stand";
  if (swept)
    for (int k = 0; k <= 15; ++k)
      b.swept.push_back(plan::gripper::toolPose(a.position + (b.position - a.position) * (k / 15.0),
                                                Eigen::Matrix3d::Identity()));
  g.path = {a, b};
  return g;
}

// Pixels where red clearly dominates: the swept volume and the flagged segment.
int reddish(const QImage& image) {
  int n = 0;
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x) {
      const QColor c = image.pixelColor(x, y);
      n += c.red() > 90 && c.red() > 2 * c.green() && c.red() > 2 * c.blue();
    }
  return n;
}

}  // namespace

class SweptVolumeTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() { QVERIFY(QDir().mkpath(kTmp)); }

  void a_colliding_motion_shows_the_swept_hand_in_red() {
    ui::SceneView plain, swept;
    for (auto* v : {&plain, &swept}) v->resize(640, 480);
    if (!swept.canRender()) QFAIL("no GLX display: run under xvfb-run");
    plain.setGeometry3D(twoSegments(false), Eigen::Isometry3d::Identity(), true);
    swept.setGeometry3D(twoSegments(true), Eigen::Isometry3d::Identity(), true);
    const QImage without = plain.grab().toImage(), with = swept.grab().toImage();
    QVERIFY(with.save(kTmp + "/swept.png"));
    // The red segment alone is a few hundred pixels; the swept boxes of a 30 cm motion cover
    // thousands.
    QVERIFY2(reddish(with) > reddish(without) + 2000,
             qPrintable(QStringLiteral("%1 red pixels with the sweep, %2 without").arg(reddish(with)).arg(reddish(without))));
  }

  void hovering_a_segment_tells_its_step_and_clearance() {
    ui::SceneView view;
    view.resize(640, 480);
    if (!view.canRender()) QFAIL("no GLX display: run under xvfb-run");
    const auto g = twoSegments(true);
    view.setGeometry3D(g, Eigen::Isometry3d::Identity(), true);
    view.grab();  // a picture places the camera
    const auto from = view.widgetPosition(g.path[0].position), to = view.widgetPosition(g.path[1].position);
    QVERIFY(from && to);
    const QPoint middle = ((*from + *to) / 2).toPoint();
    const QString text = view.segmentTextAt(middle);
    QVERIFY2(text.contains(QStringLiteral("Step 2")), qPrintable(text));
    QVERIFY2(text.contains(QStringLiteral("0.00 m: gripper's palm to stand")), qPrintable(text));
    QVERIFY2(text.contains(QStringLiteral("hits stand")), qPrintable(text));
    const auto start = view.widgetPosition(*g.start);
    QVERIFY(start);
    const QString first = view.segmentTextAt(((*start + *from) / 2).toPoint());
    QVERIFY2(first.contains(QStringLiteral("Step 1: nearest obstacle 0.06 m: gripper's palm to mug")), qPrintable(first));
    QCOMPARE(view.segmentTextAt(QPoint(2, 2)), QString());  // nothing drawn in the corner
  }
};

GW_TEST_MAIN(SweptVolumeTest)

}  // namespace swept_volume_gui_test

#include "swept_volume_gui_test.moc"
