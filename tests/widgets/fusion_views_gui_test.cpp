// RGB-D + LiDAR in the workbench: the image view's Sensor layer paints each pixel in the colour of
// the sensor its point came from, and the 3D view's Sensor colouring does the same for the cloud,
// on a worldgen cell whose depth camera misses the headphone (screenshots in the scratch folder).
#include "document/scene_geometry.h"
#include "image/image_panel.h"
#include "image/image_view.h"
#include "projection/fusion.h"
#include "scene3d/scene_view.h"
#include "support/gui_support.h"
#include "support/test_main.h"
#include "worldgen/writer.h"

#include <QApplication>
#include <QComboBox>
#include <QtTest/QtTest>

#include <cmath>

namespace fusion_views_gui_test {

using namespace gw;

namespace {

QImage shot(QWidget& w) {
  w.show();
  if (!QTest::qWaitForWindowExposed(&w)) qWarning("the widget was not exposed");
  QApplication::processEvents();
  return w.grab().toImage();
}

double distance(const QColor& a, const std::array<std::uint8_t, 3>& b) {
  return std::hypot(a.red() - b[0], a.green() - b[1], a.blue() - b[2]);
}

}  // namespace

class FusionViewsGuiTest : public QObject {
  Q_OBJECT

  std::unique_ptr<ui::Workbench> wb_;
  std::shared_ptr<const document::SceneState> scene_;

 private slots:
  void initTestCase() {
    const QString dir = test::scratch(QStringLiteral("cell"));
    worldgen::WorldgenOptions options;
    options.task = 1;
    options.seed = 7321;
    options.lidar = true;
    options.depthDropout = "headphone";
    const Status st = worldgen::writeWorkCell(options, dir.toStdString());
    QVERIFY2(st.ok(), st.error().c_str());
    wb_ = std::make_unique<ui::Workbench>(test::testSettings());
    QVERIFY(test::openAndWait(*wb_, {dir + "/scene_fused.json"}));
    scene_ = wb_->scene().current();
    QVERIFY(projection::isFusedFrame(scene_->frame()));
  }

  void the_sensor_layer_paints_each_pixel_in_its_sensors_colour() {
    ui::ImageView view;
    view.resize(800, 700);
    view.setScene(scene_);
    ui::ImageLayers layers;
    layers.masks = false;
    layers.markers = false;
    layers.sensors = true;
    view.setLayers(layers);
    view.fitToWindow();
    const QImage image = shot(view);
    QVERIFY(image.save(test::scratch(QStringLiteral("sensor_layer.png"))));
    const cv::Mat sensors = projection::sensorMap(scene_->frame());
    int lidar = 0, lidarRight = 0, densified = 0, densifiedRight = 0;
    for (int v = 0; v < sensors.rows; v += 2)
      for (int u = 0; u < sensors.cols; u += 2) {
        const auto s = static_cast<projection::PointSensor>(sensors.at<std::uint8_t>(v, u));
        if (s != projection::PointSensor::Lidar && s != projection::PointSensor::LidarDensified) continue;
        const QPointF at = view.toWidget(QPointF(u + 0.5, v + 0.5));
        const QColor c = image.pixelColor(int(at.x()), int(at.y()));
        const bool right = distance(c, document::sensorColour(static_cast<std::uint8_t>(s))) < 30;
        if (s == projection::PointSensor::Lidar) ++lidar, lidarRight += right;
        else ++densified, densifiedRight += right;
      }
    qInfo("LiDAR pixels sampled %d (%d in its colour), densified %d (%d)", lidar, lidarRight, densified, densifiedRight);
    QVERIFY(lidar > 5 && densified > 50);
    // Sampled at pixel centres at 1.25x: a neighbour's colour can bleed into a few.
    QVERIFY(lidarRight >= lidar * 8 / 10);
    QVERIFY(densifiedRight >= densified * 8 / 10);
    // Without the layer those pixels show the image.
    layers.sensors = false;
    view.setLayers(layers);
    const QImage plain = shot(view);
    QVERIFY(plain != image);
  }

  void the_3d_view_colours_the_cloud_by_sensor() {
    const document::CloudPoints cloud = document::cloudPoints(*scene_, 400000);
    QCOMPARE(cloud.sensor.size(), cloud.base.size());
    int fromLidar = 0;
    for (size_t i = 0; i < cloud.sensor.size(); ++i) {
      QCOMPARE(document::pointColour(cloud, i, document::CloudColoring::Sensor), document::sensorColour(cloud.sensor[i]));
      fromLidar += cloud.sensor[i] != std::uint8_t(projection::PointSensor::DepthCamera);
    }
    QVERIFY(fromLidar > 100);
    GW_REQUIRE_DISPLAY();
    ui::ScenePanel panel(wb_->scene(), wb_->plan());
    panel.resize(900, 700);
    auto* coloring = panel.findChild<QComboBox*>(QStringLiteral("cloudColoring"));
    QVERIFY(coloring);
    QCOMPARE(coloring->itemText(3), QStringLiteral("Sensor"));
    coloring->setCurrentIndex(3);
    QCOMPARE(panel.view().coloring(), document::CloudColoring::Sensor);
    shot(panel);
    const QImage image = shot(panel);
    QVERIFY(image.save(test::scratch(QStringLiteral("sensor_3d.png"))));
    int blue = 0, lidarColoured = 0;
    const auto depthColour = document::sensorColour(std::uint8_t(projection::PointSensor::DepthCamera));
    const auto lidarColour = document::sensorColour(std::uint8_t(projection::PointSensor::Lidar));
    const auto densColour = document::sensorColour(std::uint8_t(projection::PointSensor::LidarDensified));
    for (int y = 0; y < image.height(); ++y)
      for (int x = 0; x < image.width(); ++x) {
        const QColor c = image.pixelColor(x, y);
        blue += distance(c, depthColour) < 40;
        lidarColoured += distance(c, lidarColour) < 40 || distance(c, densColour) < 40;
      }
    qInfo("3D view: %d pixels in the depth camera's colour, %d in the LiDAR's", blue, lidarColoured);
    QVERIFY(blue > 5000);
    QVERIFY(lidarColoured > 30);
  }
};

GW_TEST_MAIN(FusionViewsGuiTest)

}  // namespace fusion_views_gui_test

#include "fusion_views_gui_test.moc"
