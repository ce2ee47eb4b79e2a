// Live frames over rosbridge: real TUM / Redwood colour + depth pairs and the organized mug PCD
// published as sensor_msgs through a WebSocket peer come out equal to the file sources' frames;
// bad messages are errors naming the topic; a busy consumer keeps one pending frame, not a queue.
#include <QElapsedTimer>
#include <QSignalSpy>
#include <QtTest>
#include <cmath>
#include <cstring>
#include <memory>
#include <opencv2/imgcodecs.hpp>

#include "rosbridge/ros_frame_source.h"
#include "transport/ros_messages.h"
#include "sensors/cloud_blob.h"
#include "sensors/frame_source.h"
#include "sensors/rgbd_input.h"
#include "support/rosbridge_test_server.h"
#include "support/test_main.h"

namespace live_sensor_test {

using namespace gw;
using rosbridge::RosLiveSource;
using rosbridge::RosLiveSourceSettings;

namespace {

const std::string kColour = "/camera/color/image_raw";
const std::string kDepth = "/camera/depth/image_rect";
const std::string kInfo = "/camera/color/camera_info";
const std::string kCloud = "/camera/depth/points";

std::string dataPath(const QString& relative) {
  return std::string(GW_DATA_DIR) + "/" + relative.toStdString();
}

Intrinsics kinect(int width = 0, int height = 0) {
  return Intrinsics{525, 525, 319.5, 239.5, width, height};
}

Eigen::Isometry3d someCameraToBase() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.5, -0.2, 0.8);
  return T;
}

// Same colour, same NaN pattern, points within `tolerance`.
void compareFrames(const Frame& live, const Frame& file, double tolerance) {
  QCOMPARE(live.bgr.size(), file.bgr.size());
  QCOMPARE(live.bgr.type(), CV_8UC3);
  QCOMPARE(cv::norm(live.bgr, file.bgr, cv::NORM_INF), 0.0);
  QCOMPARE(live.xyz.type(), CV_32FC3);
  int points = 0;
  double worst = 0;
  for (int v = 0; v < file.height(); ++v)
    for (int u = 0; u < file.width(); ++u) {
      QCOMPARE(live.hasPoint(u, v), file.hasPoint(u, v));
      if (!file.hasPoint(u, v)) continue;
      worst =
          std::max(worst, (live.pointCamera(u, v) - file.pointCamera(u, v)).cwiseAbs().maxCoeff());
      ++points;
    }
  qInfo("%d points compared, largest difference %.3g m", points, worst);
  QVERIFY(points > 1000);
  QVERIFY(worst <= tolerance);
  QVERIFY(std::abs(live.K.fx - file.K.fx) < 1e-9 && std::abs(live.K.cy - file.K.cy) < 1e-9);
  QCOMPARE(live.K.width, file.K.width);
  QVERIFY(live.cameraToBase.isApprox(file.cameraToBase, 1e-12));
}

// A server, a client connected to it and a live source on the client.
struct Rig {
  test::RosbridgeTestServer server;
  std::unique_ptr<rosbridge::RosbridgeClient> client;
  std::unique_ptr<RosLiveSource> source;

  bool start(RosLiveSourceSettings settings) {
    if (!server.listen()) return false;
    client = std::make_unique<rosbridge::RosbridgeClient>();
    source = std::make_unique<RosLiveSource>(*client, settings);
    client->connectTo(server.url());
    for (const std::string* t : {&settings.colourTopic, &settings.depthTopic,
                                 &settings.cameraInfoTopic, &settings.cloudTopic})
      if (!t->empty() && !QTest::qWaitFor([&] { return server.isSubscribed(*t); }, 5000))
        return false;
    return true;
  }
};

RosLiveSourceSettings rgbdSettings() {
  RosLiveSourceSettings s;
  s.colourTopic = kColour, s.depthTopic = kDepth, s.cameraInfoTopic = kInfo;
  return s;
}

nlohmann::json smallImage(const std::string& encoding, int w = 8, int h = 6) {
  cv::Mat m;
  if (encoding == "16UC1")
    m = cv::Mat(h, w, CV_16UC1, cv::Scalar(1000));
  else if (encoding == "mono8")
    m = cv::Mat(h, w, CV_8UC1, cv::Scalar(77));
  else
    m = cv::Mat(h, w, CV_8UC3, cv::Scalar(10, 20, 30));
  return transport::encodeImage(m, encoding, 1.0, "camera").value();
}

}  // namespace

class LiveSensorTest : public QObject {
  Q_OBJECT

 private slots:
  void rgbd_topics_give_the_file_source_frame_data() {
    QTest::addColumn<QString>("rgb");
    QTest::addColumn<QString>("depth");
    QTest::addColumn<double>("fileScale");
    QTest::addColumn<QString>("colourEncoding");
    QTest::addColumn<QString>("depthEncoding");
    QTest::addColumn<double>("topicScale");
    QTest::addColumn<bool>("cbor");  // the images as CBOR bytes (the default) or base64 JSON
    QTest::newRow("tum_16UC1_scale_5000") << "tum/TUM_color.png"
                                          << "tum/TUM_depth.png" << 5000.0 << "rgb8"
                                          << "16UC1" << 5000.0 << true;
    QTest::newRow("tum_16UC1_scale_5000_as_json") << "tum/TUM_color.png"
                                                  << "tum/TUM_depth.png" << 5000.0 << "rgb8"
                                                  << "16UC1" << 5000.0 << false;
    QTest::newRow("tum_32FC1_metres") << "tum/TUM_color.png"
                                      << "tum/TUM_depth.png" << 5000.0 << "bgra8"
                                      << "32FC1" << 1000.0 << true;
    QTest::newRow("redwood_16UC1_millimetres")
        << "redwood_livingroom/color/00003.jpg"
        << "redwood_livingroom/depth/00003.png" << 1000.0 << "bgr8"
        << "16UC1" << 1000.0 << true;
    QTest::newRow("redwood_16UC1_millimetres_as_json")
        << "redwood_livingroom/color/00003.jpg"
        << "redwood_livingroom/depth/00003.png" << 1000.0 << "bgr8"
        << "16UC1" << 1000.0 << false;
  }
  void rgbd_topics_give_the_file_source_frame() {
    QFETCH(QString, rgb);
    QFETCH(QString, depth);
    QFETCH(double, fileScale);
    QFETCH(QString, colourEncoding);
    QFETCH(QString, depthEncoding);
    QFETCH(double, topicScale);
    QFETCH(bool, cbor);
    const Eigen::Isometry3d T = someCameraToBase();
    sensors::RgbdSource files({{dataPath(rgb), dataPath(depth)}}, fileScale, kinect(), {T});
    auto expected = files.frame(0);
    QVERIFY2(expected.ok(), expected.error().c_str());

    Rig rig;
    RosLiveSourceSettings settings = rgbdSettings();
    settings.depthScale16U = topicScale;
    settings.cameraToBase = T;
    settings.cbor = cbor;
    QVERIFY(rig.start(settings));
    // Images are asked for as CBOR (or not), camera info always as JSON.
    for (const auto& r : rig.server.received())
      if (r.frame.value("op", "") == "subscribe")
        QCOMPARE(r.frame.value("compression", "none"),
                 std::string(cbor && r.frame.value("topic", "") != kInfo ? "cbor" : "none"));
    QSignalSpy ready(rig.source.get(), &RosLiveSource::frameReady);
    QSignalSpy errors(rig.source.get(), &RosLiveSource::error);

    auto colour = sensors::loadColorImage(dataPath(rgb));
    QVERIFY(colour.ok());
    cv::Mat depthImage = depthEncoding == "16UC1"
                             ? cv::imread(dataPath(depth), cv::IMREAD_UNCHANGED)
                             : sensors::loadDepthImage(dataPath(depth), fileScale).value();
    auto colourMsg = transport::encodeImage(*colour, colourEncoding.toStdString(), 1700000000.25, "cam");
    auto depthMsg =
        transport::encodeImage(depthImage, depthEncoding.toStdString(), 1700000000.262, "cam");
    QVERIFY2(colourMsg.ok(), colourMsg.error().c_str());
    QVERIFY2(depthMsg.ok(), depthMsg.error().c_str());
    QCOMPARE(
        rig.server.publish(kInfo, transport::encodeCameraInfo(kinect(640, 480), 1700000000.25, "cam")),
        1);
    QElapsedTimer clock;
    clock.start();
    QCOMPARE(rig.server.publish(kColour, *colourMsg), 1);
    QCOMPARE(rig.server.publish(kDepth, *depthMsg), 1);
    QVERIFY(ready.wait(10000));
    qInfo("colour %zu KiB + depth %zu KiB of JSON to a frame in %lld ms (send, receive, decode)",
          colourMsg->dump().size() / 1024, depthMsg->dump().size() / 1024,
          static_cast<long long>(clock.elapsed()));
    QCOMPARE(errors.count(), 0);
    QCOMPARE(rig.source->frameCount(), 1);
    auto live = rig.source->frame(0);
    QVERIFY2(live.ok(), live.error().c_str());
    compareFrames(*live, *expected, 1e-6);
    QCOMPARE(live->timestampS, 1700000000.25);
    QVERIFY(QString::fromStdString(live->source).contains(QString::fromStdString(kColour)));
  }

  void organized_point_cloud_gives_the_pcd_source_frame() {
    const std::string pcd = dataPath("pcd/table_scene_mug_stereo_textured.pcd");
    const Eigen::Isometry3d T = someCameraToBase();
    sensors::PcdSource file(pcd, T);
    auto expected = file.frame(0);
    QVERIFY2(expected.ok(), expected.error().c_str());
    auto blob = sensors::readPcdBlob(pcd, 1ull << 30);
    QVERIFY2(blob.ok(), blob.error().c_str());

    Rig rig;
    RosLiveSourceSettings settings;
    settings.colourTopic = settings.depthTopic = settings.cameraInfoTopic = "";
    settings.cloudTopic = kCloud;
    settings.cameraToBase = T;
    QVERIFY(rig.start(settings));
    QSignalSpy ready(rig.source.get(), &RosLiveSource::frameReady);
    QCOMPARE(rig.server.publish(kCloud, transport::encodePointCloud2(*blob, 12.5, "camera")), 1);
    QVERIFY(ready.wait(10000));
    auto live = rig.source->frame(0);
    QVERIFY2(live.ok(), live.error().c_str());
    compareFrames(*live, *expected, 0);
    QCOMPARE(live->timestampS, 12.5);
  }

  void unorganized_cloud_is_projected_with_the_camera_info() {
    auto tum =
        sensors::loadRgbd(dataPath("tum/TUM_color.png"), dataPath("tum/TUM_depth.png"), 5000, kinect());
    QVERIFY(tum.ok());
    // Every 7th valid pixel of the TUM frame as an x y z rgb cloud of height 1.
    std::vector<float> points;
    std::vector<cv::Point> pixels;
    for (int v = 0; v < tum->height(); v += 7)
      for (int u = 0; u < tum->width(); u += 7) {
        if (!tum->hasPoint(u, v)) continue;
        const cv::Vec3f p = tum->xyz.at<cv::Vec3f>(v, u);
        const cv::Vec3b c = tum->bgr.at<cv::Vec3b>(v, u);
        const std::uint32_t packed = (std::uint32_t(c[2]) << 16) | (c[1] << 8) | c[0];
        float rgb;
        std::memcpy(&rgb, &packed, 4);
        points.insert(points.end(), {p[0], p[1], p[2], rgb});
        pixels.emplace_back(u, v);
      }
    pcl::PCLPointCloud2 cloud;
    cloud.height = 1, cloud.width = std::uint32_t(pixels.size());
    cloud.point_step = 16, cloud.row_step = 16 * cloud.width;
    for (auto [name, offset] :
         {std::pair<const char*, int>{"x", 0}, {"y", 4}, {"z", 8}, {"rgb", 12}}) {
      pcl::PCLPointField f;
      f.name = name, f.offset = std::uint32_t(offset), f.datatype = 7, f.count = 1;
      cloud.fields.push_back(f);
    }
    cloud.data.resize(points.size() * 4);
    std::memcpy(cloud.data.data(), points.data(), cloud.data.size());

    Rig rig;
    RosLiveSourceSettings settings;
    settings.colourTopic = settings.depthTopic = "";
    settings.cameraInfoTopic = kInfo, settings.cloudTopic = kCloud;
    QVERIFY(rig.start(settings));
    QSignalSpy ready(rig.source.get(), &RosLiveSource::frameReady);
    QSignalSpy errors(rig.source.get(), &RosLiveSource::error);
    rig.server.publish(kCloud, transport::encodePointCloud2(cloud, 0, "camera"));
    QVERIFY(errors.wait(5000));  // no camera info yet: nothing to project into
    QVERIFY(errors[0][0].toString().contains("needs camera info"));
    rig.server.publish(kInfo, transport::encodeCameraInfo(kinect(640, 480), 0, "camera"));
    rig.server.publish(kCloud, transport::encodePointCloud2(cloud, 0, "camera"));
    QVERIFY(ready.wait(5000));
    auto live = rig.source->frame(0);
    QVERIFY2(live.ok(), live.error().c_str());
    QVERIFY(live->fromLidar());
    QCOMPARE(int(live->lidarCamera.size()), int(pixels.size()));
    for (const cv::Point& px : pixels) {
      QVERIFY(live->hasPoint(px.x, px.y));
      QVERIFY((live->pointCamera(px.x, px.y) - tum->pointCamera(px.x, px.y)).norm() < 1e-6);
      QCOMPARE(live->bgr.at<cv::Vec3b>(px), tum->bgr.at<cv::Vec3b>(px));
    }
  }

  void bad_messages_are_errors_naming_the_topic_data() {
    QTest::addColumn<QString>("topic");
    QTest::addColumn<QString>("message");  // JSON
    QTest::addColumn<QString>("problem");
    auto wrongStep = smallImage("rgb8");
    wrongStep["step"] = 8 * 3 - 1;
    auto truncated = smallImage("bgr8");
    truncated["data"] = truncated["data"].get<std::string>().substr(0, 40);
    auto unknown = smallImage("rgb8");
    unknown["encoding"] = "yuv422";
    auto notBase64 = smallImage("rgb8");
    notBase64["data"] = "***not base64***";
    auto badByte = smallImage("mono8", 2, 1);
    badByte["data"] = {1, 300};
    auto tooBig = smallImage("rgb8");
    tooBig["width"] = 1000000;
    auto depthOnColour = smallImage("16UC1");
    auto badInfo = transport::encodeCameraInfo(kinect(8, 6), 0, "cam");
    badInfo["k"] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    auto row = [&](const char* name, const std::string& topic, const nlohmann::json& j,
                   const char* problem) {
      QTest::newRow(name) << QString::fromStdString(topic) << QString::fromStdString(j.dump())
                          << problem;
    };
    row("wrong_step", kColour, wrongStep, "step 23 is less than width 8 x 3 bytes");
    row("truncated_data", kColour, truncated, "(truncated)");
    row("unknown_encoding", kColour, unknown, "unknown image encoding 'yuv422'");
    row("data_not_base64", kColour, notBase64, "not valid base64");
    row("byte_array_out_of_range", kColour, badByte, "\"data\"[1] is not a byte");
    row("absurd_width", kColour, tooBig, "\"width\" is 1000000");
    row("depth_on_the_colour_topic", kColour, depthOnColour, "not a colour image");
    row("colour_on_the_depth_topic", kDepth, smallImage("rgb8"), "not depth");
    row("camera_info_without_focal_length", kInfo, badInfo, "not a pinhole matrix");
    row("not_an_image", kColour, nlohmann::json{{"data", "x"}}, "\"width\" is missing");
  }
  void bad_messages_are_errors_naming_the_topic() {
    QFETCH(QString, topic);
    QFETCH(QString, message);
    QFETCH(QString, problem);
    Rig rig;
    RosLiveSourceSettings settings = rgbdSettings();
    settings.cbor = false;  // the messages are JSON as they are written here (bad base64 included)
    QVERIFY(rig.start(settings));
    QSignalSpy errors(rig.source.get(), &RosLiveSource::error);
    rig.server.publish(topic.toStdString(), nlohmann::json::parse(message.toStdString()));
    QVERIFY(errors.wait(5000));
    const QString error = errors[0][0].toString();
    QVERIFY2(error.startsWith(topic + ":"), qPrintable(error));
    QVERIFY2(error.contains(problem), qPrintable(error));
    QCOMPARE(rig.source->frameCount(), 0);
    QVERIFY(rig.client->isConnected());
  }

  void bad_point_clouds_are_errors_naming_the_topic_data() {
    QTest::addColumn<QString>("change");
    QTest::addColumn<QString>("problem");
    QTest::newRow("truncated_data") << "truncated"
                                    << "(truncated)";
    QTest::newRow("field_outside_the_point") << "field"
                                             << "lies outside point_step 16";
    QTest::newRow("row_step_too_small") << "row_step"
                                        << "row_step 10 is less than width 4";
    QTest::newRow("no_xyz") << "no_xyz"
                            << "no x y z fields";
  }
  void bad_point_clouds_are_errors_naming_the_topic() {
    QFETCH(QString, change);
    QFETCH(QString, problem);
    pcl::PCLPointCloud2 cloud;
    cloud.width = 4, cloud.height = 1, cloud.point_step = 16, cloud.row_step = 64;
    for (auto [name, offset] : {std::pair<const char*, int>{"x", 0}, {"y", 4}, {"z", 8}}) {
      pcl::PCLPointField f;
      f.name = name, f.offset = std::uint32_t(offset), f.datatype = 7, f.count = 1;
      cloud.fields.push_back(f);
    }
    cloud.data.assign(64, 0);
    auto msg = transport::encodePointCloud2(cloud, 0, "camera");
    if (change == "truncated")
      msg["data"] = transport::encodePointCloud2(
          [&] {
            auto c = cloud;
            c.data.resize(40);
            return c;
          }(),
          0, "")["data"];
    if (change == "field") msg["fields"][2]["offset"] = 14;
    if (change == "row_step") msg["row_step"] = 10;
    if (change == "no_xyz") msg["fields"][0]["name"] = "intensity";
    Rig rig;
    RosLiveSourceSettings settings;
    settings.colourTopic = settings.depthTopic = "";
    settings.cloudTopic = kCloud;
    settings.intrinsics = kinect(640, 480);
    QVERIFY(rig.start(settings));
    QSignalSpy errors(rig.source.get(), &RosLiveSource::error);
    rig.server.publish(kCloud, msg);
    QVERIFY(errors.wait(5000));
    const QString error = errors[0][0].toString();
    QVERIFY2(error.startsWith(QString::fromStdString(kCloud)), qPrintable(error));
    QVERIFY2(error.contains(problem), qPrintable(error));
  }

  void byte_arrays_and_big_endian_depth_decode_like_base64() {
    cv::Mat depth(3, 4, CV_16UC1);
    for (int i = 0; i < 12; ++i) depth.at<std::uint16_t>(i / 4, i % 4) = std::uint16_t(i * 257 + 3);
    auto base64 = transport::encodeImage(depth, "16UC1", 0, "cam").value();
    nlohmann::json array = base64, bigEndian = base64;
    array["data"] = nlohmann::json::array();
    std::string be;
    for (int i = 0; i < 12; ++i) {
      const std::uint16_t d = depth.at<std::uint16_t>(i / 4, i % 4);
      array["data"].push_back(d & 0xff), array["data"].push_back(d >> 8);
      be.push_back(char(d >> 8)), be.push_back(char(d & 0xff));
    }
    bigEndian["is_bigendian"] = 1;
    bigEndian["data"] = QByteArray::fromStdString(be).toBase64().toStdString();
    for (const auto& msg : {base64, array, bigEndian}) {
      auto image = transport::decodeImage(msg, "/depth");
      QVERIFY2(image.ok(), image.error().c_str());
      QCOMPARE(cv::norm(image->image, depth, cv::NORM_INF), 0.0);
    }
  }

  void colour_and_depth_pair_only_within_the_stamp_tolerance() {
    Rig rig;
    QVERIFY(rig.start(rgbdSettings()));
    QSignalSpy ready(rig.source.get(), &RosLiveSource::frameReady);
    const cv::Mat colour(24, 32, CV_8UC3, cv::Scalar(1, 2, 3));
    const cv::Mat depth(24, 32, CV_16UC1, cv::Scalar(1500));
    rig.server.publish(kInfo,
                       transport::encodeCameraInfo(Intrinsics{30, 30, 15.5, 11.5, 32, 24}, 0, ""));
    rig.server.publish(kColour, transport::encodeImage(colour, "bgr8", 5.000, "").value());
    rig.server.publish(kDepth, transport::encodeImage(depth, "16UC1", 5.030, "").value());  // 30 ms
    QVERIFY(!ready.wait(300));
    rig.server.publish(kDepth, transport::encodeImage(depth, "16UC1", 5.015, "").value());  // 15 ms
    QVERIFY(ready.wait(5000));
    auto frame = rig.source->frame(0);
    QVERIFY(frame.ok());
    QVERIFY(std::abs(frame->timestampS - 5.0) < 1e-6);
    QVERIFY(std::abs(frame->pointCamera(15, 11).z() - 1.5) < 1e-6);
  }

  void busy_consumer_keeps_one_pending_frame_and_counts_the_dropped() {
    Rig rig;
    QVERIFY(rig.start(rgbdSettings()));
    for (const auto& r : rig.server.received())
      if (r.frame["op"] == "subscribe") QCOMPARE(r.frame["queue_length"], nlohmann::json(1));
    QSignalSpy ready(rig.source.get(), &RosLiveSource::frameReady);
    rig.server.publish(kInfo,
                       transport::encodeCameraInfo(Intrinsics{30, 30, 15.5, 11.5, 32, 24}, 0, ""));
    rig.source->setBusy(true);
    constexpr int kFrames = 50;
    for (int i = 0; i < kFrames; ++i) {
      const double stamp = 10 + i / 30.0;
      const cv::Mat colour(24, 32, CV_8UC3, cv::Scalar(i, i, i));
      const cv::Mat depth(24, 32, CV_16UC1, cv::Scalar(1000 + i));
      rig.server.publish(kColour, transport::encodeImage(colour, "rgb8", stamp, "").value());
      rig.server.publish(kDepth, transport::encodeImage(depth, "16UC1", stamp + 0.004, "").value());
    }
    QTRY_COMPARE_WITH_TIMEOUT(rig.source->framesReceived(), std::uint64_t(kFrames), 10000);
    QCOMPARE(ready.count(), 0);
    QCOMPARE(rig.source->frameCount(), 0);
    QVERIFY(rig.source->hasPending());
    QCOMPARE(rig.source->framesDropped(), std::uint64_t(kFrames - 1));

    rig.source->setBusy(false);
    QCOMPARE(ready.count(), 1);
    QVERIFY(!rig.source->hasPending());
    auto newest = rig.source->frame(0);
    QVERIFY(newest.ok());
    QVERIFY(std::abs(newest->timestampS - (10 + (kFrames - 1) / 30.0)) < 1e-6);
    QCOMPARE(int(newest->bgr.at<cv::Vec3b>(0, 0)[0]), kFrames - 1);
    QVERIFY(std::abs(newest->pointCamera(15, 11).z() - (1000 + kFrames - 1) / 1000.0) < 1e-6);
    QVERIFY(rig.source->frameRateHz() > 0);
  }

  void no_frame_before_one_arrives() {
    Rig rig;
    QVERIFY(rig.start(rgbdSettings()));
    QCOMPARE(rig.source->frameCount(), 0);
    auto frame = rig.source->frame(0);
    QVERIFY(!frame.ok());
    QVERIFY(QString::fromStdString(frame.error()).contains("no frame has arrived yet"));
    QVERIFY(
        QString::fromStdString(rig.source->describe()).contains(QString::fromStdString(kColour)));
  }
};

GW_TEST_GUILESS_MAIN(LiveSensorTest)

}  // namespace live_sensor_test

#include "live_sensor_test.moc"
