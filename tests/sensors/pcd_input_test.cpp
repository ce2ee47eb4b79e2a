// Organized colour PCDs: both shared scenes load with the intrinsics recovered from their points,
// and a float-packed `x y z rgb` cloud gives back the camera and colours it was made with.
#include "sensors/cloud_blob.h"
#include "sensors/pcd_input.h"
#include "support/test_files.h"
#include "support/test_main.h"

#include <QtTest>

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstring>

namespace pcd_input_test {

using namespace gw;

class PcdInputTest : public QObject {
  Q_OBJECT

 private slots:
  // The expected camera comes from a second reader: PCL loads the same file, and a least-squares
  // fit of each pixel's column against x/z (and row against y/z) over its finite points, done
  // here, gives fx, cx (fy, cy). The Kinect scene must also be the OpenNI default camera that
  // recorded it (fx = fy = 525, principal point at the image centre 319.5, 239.5).
  void shared_pcd_scenes_load_with_the_camera_of_their_points_data() {
    QTest::addColumn<QString>("file");
    QTest::addColumn<bool>("openNiDefault");
    QTest::newRow("kinect_milk_carton") << "pcd/milk_cartoon_all_small_clorox.pcd" << true;
    QTest::newRow("stereo_mug") << "pcd/table_scene_mug_stereo_textured.pcd" << false;
  }
  void shared_pcd_scenes_load_with_the_camera_of_their_points() {
    QFETCH(QString, file);
    QFETCH(bool, openNiDefault);
    const std::string path = test::dataPath(file.toStdString());
    pcl::PointCloud<pcl::PointXYZRGBA> cloud;
    QCOMPARE(pcl::io::loadPCDFile(path, cloud), 0);
    QCOMPARE(int(cloud.width), 640);
    QCOMPARE(int(cloud.height), 480);
    // Sums of the two linear fits u = fx * (x/z) + cx and v = fy * (y/z) + cy.
    double su = 0, sa = 0, saa = 0, sau = 0, sv = 0, sb = 0, sbb = 0, sbv = 0;
    int n = 0;
    double r = 0, g = 0, b = 0;
    for (int v = 0; v < 480; ++v)
      for (int u = 0; u < 640; ++u) {
        const auto& p = cloud.at(u, v);
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || p.z <= 0) continue;
        const double a = double(p.x) / p.z, c = double(p.y) / p.z;
        su += u, sa += a, saa += a * a, sau += a * u;
        sv += v, sb += c, sbb += c * c, sbv += c * v;
        r += p.r, g += p.g, b += p.b;
        ++n;
      }
    QVERIFY(n > 100000);
    const double fx = (n * sau - sa * su) / (n * saa - sa * sa), cx = (su - fx * sa) / n;
    const double fy = (n * sbv - sb * sv) / (n * sbb - sb * sb), cy = (sv - fy * sb) / n;
    qInfo("%s: %d finite points, PCL + fit: fx %.4f fy %.4f cx %.4f cy %.4f", qPrintable(file), n, fx, fy, cx, cy);
    if (openNiDefault) {
      QVERIFY(std::abs(fx - 525) < 0.01 && std::abs(fy - 525) < 0.01);
      QVERIFY(std::abs(cx - 319.5) < 0.01 && std::abs(cy - 239.5) < 0.01);
    }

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
    QCOMPARE(fit->points, n);
    QVERIFY2(std::abs(frame->K.fx - fx) < 0.01, qPrintable(QString::number(frame->K.fx, 'f', 4)));
    QVERIFY2(std::abs(frame->K.fy - fy) < 0.01, qPrintable(QString::number(frame->K.fy, 'f', 4)));
    QVERIFY2(std::abs(frame->K.cx - cx) < 0.01, qPrintable(QString::number(frame->K.cx, 'f', 4)));
    QVERIFY2(std::abs(frame->K.cy - cy) < 0.01, qPrintable(QString::number(frame->K.cy, 'f', 4)));
    QVERIFY(fit->rmsPx < 0.1);
    // The colours are PCL's, channel for channel (the frame stores BGR): their means agree.
    double fr = 0, fg = 0, fb = 0;
    int nf = 0;
    for (int v = 0; v < 480; ++v)
      for (int u = 0; u < 640; ++u) {
        if (!frame->hasPoint(u, v)) continue;
        const cv::Vec3b c = frame->bgr.at<cv::Vec3b>(v, u);
        fb += c[0], fg += c[1], fr += c[2];
        ++nf;
      }
    QCOMPARE(nf, n);
    QVERIFY(std::abs(fr / n - r / n) < 0.5 && std::abs(fg / n - g / n) < 0.5 && std::abs(fb / n - b / n) < 0.5);
    QVERIFY(r / n + g / n + b / n > 30);  // colour came through, not a black image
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

GW_TEST_APPLESS_MAIN(PcdInputTest)

}  // namespace pcd_input_test

#include "pcd_input_test.moc"
