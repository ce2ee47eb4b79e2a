// The image view (widgets/image/image_view.h) on the perceived sample, checked pixel by pixel
// against the frame itself: the fit to the window by hand (scale and letterbox), the frame's own
// colours where no layer is drawn, the confidence heatmap at full and half opacity against the
// shared colour scale, the mask layer only over masked pixels, zoom about the cursor, and the
// hover readout of the pixel under the mouse.
#include "document/colour_scale.h"
#include "image/image_view.h"
#include "support/gui_support.h"
#include "support/test_main.h"

#include <QApplication>
#include <QtTest/QtTest>

#include <cmath>
#include <optional>

namespace image_view_gui_test {

using namespace gw;

namespace {

QColor frameColour(const Frame& f, int u, int v) {
  const cv::Vec3b c = f.bgr.at<cv::Vec3b>(v, u);
  return QColor(c[2], c[1], c[0]);
}

bool near(const QColor& a, const QColor& b, int tolerance) {
  return std::abs(a.red() - b.red()) <= tolerance && std::abs(a.green() - b.green()) <= tolerance &&
         std::abs(a.blue() - b.blue()) <= tolerance;
}

QString describe(const QColor& a, const QColor& b) {
  return QStringLiteral("(%1, %2, %3) vs (%4, %5, %6)")
      .arg(a.red()).arg(a.green()).arg(a.blue()).arg(b.red()).arg(b.green()).arg(b.blue());
}

}  // namespace

class ImageViewGuiTest : public QObject {
  Q_OBJECT

  std::unique_ptr<ui::Workbench> wb_;
  std::shared_ptr<const document::SceneState> scene_;

  // The widget pixels whose centre falls well inside one image pixel at 1.25x (never on a seam),
  // with that image pixel.
  template <typename Check>
  void eachSampledPixel(const ui::ImageView& view, Check check) {
    for (int y = 60; y < 640; y += 23)
      for (int x = 5; x < 795; x += 29) {
        const QPointF image = view.toImage(QPointF(x + 0.5, y + 0.5));
        const double fu = image.x() - std::floor(image.x()), fv = image.y() - std::floor(image.y());
        if (fu < 0.2 || fu > 0.8 || fv < 0.2 || fv > 0.8) continue;
        check(x, y, int(std::floor(image.x())), int(std::floor(image.y())));
      }
  }

 private slots:
  void initTestCase() {
    wb_ = std::make_unique<ui::Workbench>(test::testSettings());
    QVERIFY(test::openAndWait(*wb_, {test::sampleScene()}));
    scene_ = wb_->scene().current();
    QCOMPARE(scene_->frame().width(), 640);
    QCOMPARE(scene_->frame().height(), 480);
  }

  // 640x480 in 800x700: the scale is min(800/640, 700/480) = 1.25, the picture 800x600, centred
  // with 50 px above and below.
  void the_frame_fits_the_window_centred_at_the_scale_computed_by_hand() {
    ui::ImageView view;
    view.resize(800, 700);
    view.setScene(scene_);
    view.fitToWindow();
    QCOMPARE(view.zoom(), 1.25);
    QCOMPARE(view.toWidget(QPointF(0, 0)), QPointF(0, 50));
    QCOMPARE(view.toWidget(QPointF(640, 480)), QPointF(800, 650));
    QCOMPARE(view.toImage(view.toWidget(QPointF(123.25, 77.5))), QPointF(123.25, 77.5));
  }

  void with_no_layer_the_view_shows_the_frames_own_colours() {
    ui::ImageView view;
    view.resize(800, 700);
    view.setScene(scene_);
    view.setLayers(ui::ImageLayers{false, 0.6, false, false, false, false, false});
    const QImage shot = view.grab().toImage();
    QCOMPARE(shot.pixelColor(400, 20), QColor(40, 40, 44));  // the letterbox above the picture
    int checked = 0;
    eachSampledPixel(view, [&](int x, int y, int u, int v) {
      const QColor want = frameColour(scene_->frame(), u, v), got = shot.pixelColor(x, y);
      if (!near(got, want, 1)) QFAIL(qPrintable(QStringLiteral("pixel (%1, %2) of the frame: ").arg(u).arg(v) + describe(got, want)));
      ++checked;
    });
    QVERIFY(checked > 200);
  }

  // At opacity 1 a pixel with a confidence is its colour on the shared scale; at 0.5 it is halfway
  // between that and the frame's colour; without one it is the frame's colour.
  void the_heatmap_colours_each_pixel_by_its_confidence_at_the_set_opacity() {
    const cv::Mat& confidence = scene_->perception().confidence.confidence;
    QCOMPARE(confidence.rows, 480);
    for (const double opacity : {1.0, 0.5}) {
      ui::ImageView view;
      view.resize(800, 700);
      view.setScene(scene_);
      view.setLayers(ui::ImageLayers{true, opacity, false, false, false, false, false});
      const QImage shot = view.grab().toImage();
      int scored = 0, unscored = 0;
      eachSampledPixel(view, [&](int x, int y, int u, int v) {
        if (x > 700) return;  // the colour bar is drawn at the right-hand edge
        const double c = confidence.at<double>(v, u);
        const QColor base = frameColour(scene_->frame(), u, v), got = shot.pixelColor(x, y);
        QColor want = base;
        if (std::isfinite(c)) {
          unsigned char rgb[3];
          document::scaleRgb(std::clamp(c, 0.0, 1.0), rgb);
          want = QColor(int(std::lround(rgb[0] * opacity + base.red() * (1 - opacity))),
                        int(std::lround(rgb[1] * opacity + base.green() * (1 - opacity))),
                        int(std::lround(rgb[2] * opacity + base.blue() * (1 - opacity))));
          ++scored;
        } else {
          ++unscored;
        }
        if (!near(got, want, 3))
          QFAIL(qPrintable(QStringLiteral("opacity %1, pixel (%2, %3), confidence %4: ").arg(opacity).arg(u).arg(v).arg(c) +
                           describe(got, want)));
      });
      QVERIFY2(scored > 50, qPrintable(QStringLiteral("%1 scored, %2 not").arg(scored).arg(unscored)));
    }
  }

  void the_mask_layer_tints_masked_pixels_only() {
    const cv::Mat& labels = scene_->perception().segmentation.labels;
    QCOMPARE(labels.rows, 480);
    ui::ImageView view;
    view.resize(800, 700);
    view.setScene(scene_);
    view.setLayers(ui::ImageLayers{false, 0.6, true, false, false, false, false});
    const QImage shot = view.grab().toImage();
    int masked = 0, tinted = 0;
    eachSampledPixel(view, [&](int x, int y, int u, int v) {
      const QColor base = frameColour(scene_->frame(), u, v), got = shot.pixelColor(x, y);
      if (labels.at<std::int32_t>(v, u) > 0) {
        ++masked;
        tinted += near(got, base, 6) ? 0 : 1;
      } else if (!near(got, base, 1)) {
        QFAIL(qPrintable(QStringLiteral("unmasked pixel (%1, %2) changed: ").arg(u).arg(v) + describe(got, base)));
      }
    });
    QVERIFY2(masked >= 3, qPrintable(QString::number(masked)));
    QCOMPARE(tinted, masked);
  }

  // Zooming keeps the image point under the cursor where it was; hovering reports the pixel
  // under the mouse with the frame's own 3D point for it.
  void zoom_keeps_the_point_under_the_cursor_and_hover_reads_that_pixel() {
    ui::ImageView view;
    view.resize(800, 700);
    view.setScene(scene_);
    view.show();
    const QPointF cursor(310.5, 240.5);
    const QPointF before = view.toImage(cursor);
    view.zoomBy(2, cursor);
    QCOMPARE(view.zoom(), 2.5);
    QVERIFY((view.toImage(cursor) - before).manhattanLength() < 1e-9);
    std::optional<document::PixelReadout> readout;
    connect(&view, &ui::ImageView::hovered, this, [&](const document::PixelReadout& r) { readout = r; });
    QTest::mouseMove(&view, cursor.toPoint());
    QTRY_VERIFY(readout.has_value());
    const QPointF image = view.toImage(QPointF(cursor.toPoint()));
    const int u = int(std::floor(image.x() + 0.5)), v = int(std::floor(image.y() + 0.5));
    QCOMPARE(readout->u, u);
    QCOMPARE(readout->v, v);
    QVERIFY(readout->inside);
    QCOMPARE(readout->hasPoint, scene_->frame().hasPoint(u, v));
    if (readout->hasPoint) QVERIFY((readout->camera - scene_->frame().pointCamera(u, v)).norm() < 1e-9);
    // Double-clicking the background fits the picture to the window again.
    QTest::mouseDClick(&view, Qt::LeftButton, Qt::NoModifier, QPoint(5, 5));
    QCOMPARE(view.zoom(), 1.25);
  }
};

int testMain(int argc, char** argv) {
  if (!qEnvironmentVariableIsSet("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  ImageViewGuiTest test;
  return QTest::qExec(&test, argc, argv);
}

GW_TEST_CUSTOM_MAIN(testMain)

}  // namespace image_view_gui_test

#include "image_view_gui_test.moc"
