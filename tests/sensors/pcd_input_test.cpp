// Organized colour PCDs: both shared scenes load with the intrinsics recovered from their points,
// and a float-packed `x y z rgb` cloud gives back the camera and colours it was made with.
#include "sensors/cloud_blob.h"
#include "sensors/pcd_input.h"
#include "support/test_files.h"

#include <QtTest>

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstring>

using namespace gw;

class PcdInputTest : public QObject {
  Q_OBJECT

 private slots:
  void shared_pcd_scenes_load_with_plausible_intrinsics_data() {
    QTest::addColumn<QString>("file");
    QTest::addColumn<double>("fx");
    QTest::addColumn<double>("fy");
    QTest::addColumn<double>("cx");
    QTest::addColumn<double>("cy");
    QTest::addColumn<double>("tolerance");
    QTest::addColumn<int>("minPoints");
    // Measured with this loader: the Kinect scene is the familiar fx = fy = 525 camera (fit
    // residual 0), the stereo rig a narrower lens (fx = fy = 964.36, residual 0.004 px).
    QTest::newRow("kinect_milk_carton") << "pcd/milk_cartoon_all_small_clorox.pcd" << 525.0 << 525.0
                                        << 319.5 << 239.5 << 0.01 << 240000;
    QTest::newRow("stereo_mug") << "pcd/table_scene_mug_stereo_textured.pcd" << 964.3587 << 964.3586
                                << 319.8071 << 223.3641 << 0.01 << 200000;
  }
  void shared_pcd_scenes_load_with_plausible_intrinsics() {
    QFETCH(QString, file);
    QFETCH(double, fx);
    QFETCH(double, fy);
    QFETCH(double, cx);
    QFETCH(double, cy);
    QFETCH(double, tolerance);
    QFETCH(int, minPoints);
    const std::string path = test::dataPath(file.toStdString());
    auto frame = sensors::loadOrganizedPcd(path);
    QVERIFY2(frame.ok(), frame.error().c_str());
    QCOMPARE(frame->bgr.type(), CV_8UC3);
    QCOMPARE(frame->xyz.type(), CV_32FC3);
    QCOMPARE(frame->width(), 640);
    QCOMPARE(frame->height(), 480);
    QCOMPARE(frame->K.width, 640);
    QCOMPARE(frame->source, path);
    auto fit = sensors::recoverIntrinsics(frame->xyz, path);
    QVERIFY2(fit.ok(), fit.error().c_str());
    qInfo("%s: %d points, fx %.4f fy %.4f cx %.4f cy %.4f, rms %.4f px", qPrintable(file),
          fit->points, fit->K.fx, fit->K.fy, fit->K.cx, fit->K.cy, fit->rmsPx);
    QVERIFY(fit->points >= minPoints);
    QVERIFY(std::abs(frame->K.fx - fx) < tolerance);
    QVERIFY(std::abs(frame->K.fy - fy) < tolerance);
    QVERIFY(std::abs(frame->K.cx - cx) < tolerance);
    QVERIFY(std::abs(frame->K.cy - cy) < tolerance);
    QVERIFY(fit->rmsPx < 0.1);
    const cv::Scalar mean = cv::mean(frame->bgr);
    QVERIFY(mean[0] + mean[1] + mean[2] > 30);  // colour came through, not a black image
  }

  void float_packed_rgb_cloud_gives_back_its_camera_and_colours() {
    const int w = 64, h = 48;
    const double fx = 300, fy = 310, cx = 31.5, cy = 23.0;
    pcl::PointCloud<pcl::PointXYZRGB> cloud(w, h);
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        auto& p = cloud.at(u, v);
        const float z = 1.0f + 0.01f * float(u + v);
        p.x = float((u - cx) * z / fx), p.y = float((v - cy) * z / fy), p.z = z;
        p.r = std::uint8_t(4 * u), p.g = std::uint8_t(5 * v), p.b = 200;
        if (u == 3 && v == 4) p.x = p.y = p.z = std::nanf("");
      }
    }
    const std::string path = test::tmpPath("packed_rgb.pcd");
    QCOMPARE(pcl::io::savePCDFileBinary(path, cloud), 0);
    auto frame = sensors::loadOrganizedPcd(path);
    QVERIFY2(frame.ok(), frame.error().c_str());
    QVERIFY(std::abs(frame->K.fx - fx) < 1e-3 && std::abs(frame->K.fy - fy) < 1e-3);
    QVERIFY(std::abs(frame->K.cx - cx) < 1e-3 && std::abs(frame->K.cy - cy) < 1e-3);
    QCOMPARE(frame->bgr.at<cv::Vec3b>(10, 20), cv::Vec3b(200, 50, 80));
    QVERIFY(!frame->hasPoint(3, 4));
    QVERIFY(frame->hasPoint(4, 4));
  }

  // A blob whose declared fields do not fit its 12-byte point record (as a PointCloud2 message
  // from a recording or a live topic may declare them) is refused before a byte is read; the
  // same blob with the fields where they fit gives its points.
  void a_field_past_the_point_record_is_refused() {
    pcl::PCLPointCloud2 blob;
    blob.width = 2, blob.height = 1, blob.point_step = 12, blob.row_step = 24;
    for (const char* name : {"x", "y", "z"}) {
      pcl::PCLPointField f;
      f.name = name, f.datatype = pcl::PCLPointField::FLOAT32, f.count = 1;
      blob.fields.push_back(f);
    }
    const float values[6] = {0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f};
    blob.data.resize(sizeof values);
    std::memcpy(blob.data.data(), values, sizeof values);
    blob.fields[0].offset = 0, blob.fields[1].offset = 4, blob.fields[2].offset = 8;
    auto ok = sensors::extractCloud(blob, false, "cloud.msg");
    QVERIFY2(ok.ok(), ok.ok() ? "" : ok.error().c_str());
    QCOMPARE(ok->xyz[1], Eigen::Vector3f(0.4f, 0.5f, 0.6f));
    blob.fields[2].offset = 10;  // bytes 10..13 of a 12-byte record
    auto past = sensors::extractCloud(blob, false, "cloud.msg");
    QVERIFY(!past.ok());
    QCOMPARE(past.error(), std::string("cloud.msg: field 'z' lies outside the point record (corrupt)"));
    blob.fields[2].offset = 8;
    blob.fields[2].datatype = pcl::PCLPointField::FLOAT64;  // 8 bytes from offset 8
    auto wide = sensors::extractCloud(blob, false, "cloud.msg");
    QVERIFY(!wide.ok());
    QCOMPARE(wide.error(), std::string("cloud.msg: field 'z' lies outside the point record (corrupt)"));
  }

  // Depth sensors that write "no return" as 0 instead of NaN (OpenNI's organized clouds): a point
  // at z = 0 (or behind the camera) is no point; it must not become a 3D point at the camera's
  // centre, and the intrinsics come from the valid points alone.
  void zero_and_negative_depth_points_are_invalid() {
    const int w = 40, h = 30;
    const double fx = 250, fy = 260, cx = 19.5, cy = 14.5;
    pcl::PointCloud<pcl::PointXYZRGB> cloud(w, h);
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        auto& p = cloud.at(u, v);
        const float z = 0.8f + 0.005f * float(u);
        p.x = float((u - cx) * z / fx), p.y = float((v - cy) * z / fy), p.z = z;
        p.r = p.g = p.b = 100;
        if (v == 5 && u < 10) p.x = p.y = p.z = 0.0f;  // ten zero-depth points in a row
        if (v == 6 && u == 7) p.z = -p.z;                 // one behind the camera
      }
    }
    const std::string path = test::tmpPath("zero_depth.pcd");
    QCOMPARE(pcl::io::savePCDFileBinary(path, cloud), 0);
    auto frame = sensors::loadOrganizedPcd(path);
    QVERIFY2(frame.ok(), frame.error().c_str());
    for (int u = 0; u < 10; ++u) QVERIFY2(!frame->hasPoint(u, 5), std::to_string(u).c_str());
    QVERIFY(!frame->hasPoint(7, 6));
    QVERIFY(frame->hasPoint(10, 5));
    QVERIFY(frame->hasPoint(6, 6));
    QVERIFY(std::isnan(frame->xyz.at<cv::Vec3f>(5, 0)[0]));
    int valid = 0;
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) valid += frame->hasPoint(u, v);
    QCOMPARE(valid, w * h - 11);
    QVERIFY(std::abs(frame->K.fx - fx) < 1e-2 && std::abs(frame->K.fy - fy) < 1e-2);
    QVERIFY(std::abs(frame->K.cx - cx) < 1e-2 && std::abs(frame->K.cy - cy) < 1e-2);
  }
};

QTEST_APPLESS_MAIN(PcdInputTest)
#include "pcd_input_test.moc"
