// ROS 1 bags written by Debian's python3-rosbag from the shared frames (tests/recordings/
// write_bag.py), opened through the format registry as the workbench and `perceive --bag` open
// them: every image encoding and compressed form gives the frame the shared files give, colour
// and depth are paired by time, /tf and /tf_static give the camera pose, and bad bags are errors
// naming the file and the record.
#include "document/input_source.h"
#include "support/recording_writers.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <tuple>

namespace bag_recording_test {

using namespace gw;
using test::openRecording;
using test::scratch;

class BagRecordingTest : public QObject {
  Q_OBJECT
  std::string tumBag_, redwoodBag_, compressedBag_;

 private slots:
  void initTestCase() {
    std::filesystem::create_directories(scratch(""));
    tumBag_ = scratch("tum.bag"), redwoodBag_ = scratch("redwood.bag");
    compressedBag_ = scratch("redwood_compressed.bag");
    for (const auto& [kind, path, extra] :
         {std::tuple{"tum", tumBag_, QStringList{}}, std::tuple{"redwood", redwoodBag_, QStringList{}},
          std::tuple{"redwood", compressedBag_, QStringList{"--compressed"}}}) {
      const std::string error = test::writeBag(kind, path, extra);
      QVERIFY2(error.empty(), error.c_str());
    }
  }

  void a_bag_is_a_recording_and_lists_its_topics_with_their_types() {
    QCOMPARE(QString::fromStdString(document::classifyInput({tumBag_}).value()), QStringLiteral("recording"));
    auto in = document::openInput({tumBag_});
    QVERIFY2(in, in ? "" : in.error().c_str());
    QCOMPARE(QString::fromStdString(in->kind), QStringLiteral("recording"));
    QCOMPARE(int(in->topics.size()), 10);
    bool sawCloud = false;
    for (const auto& t : in->topics) {
      QCOMPARE(t.messages, 1);
      sawCloud = sawCloud || (t.topic == "/camera/depth_registered/points" && t.type == "sensor_msgs/PointCloud2");
    }
    QVERIFY(sawCloud);
  }

  void the_default_topics_come_from_the_message_types_and_names() {
    auto in = document::openInput({tumBag_});
    QVERIFY(in);
    QCOMPARE(QString::fromStdString(in->chosen.rgb), QStringLiteral("/camera/rgb/image_bgr"));
    QCOMPARE(QString::fromStdString(in->chosen.depth), QStringLiteral("/camera/depth/image"));
    QCOMPARE(QString::fromStdString(in->chosen.info), QStringLiteral("/camera/rgb/camera_info"));
    QVERIFY(in->chosen.cloud.empty());
  }

  void every_image_form_gives_the_frame_of_the_shared_files_data() {
    QTest::addColumn<QString>("rgb");
    QTest::addColumn<QString>("depth");
    QTest::addColumn<double>("maxColourGap");   // per channel, 0..255
    QTest::addColumn<double>("meanColourGap");
    QTest::addColumn<double>("maxPointGap");    // metres
    // 16UC1 holds millimetres (REP 118): TUM's 0.2 mm steps rounded to 1 mm.
    QTest::newRow("rgb8 colour, 32FC1 metres") << "/camera/rgb/image_color" << "/camera/depth/image" << 0.0 << 0.0 << 1e-6;
    QTest::newRow("bgr8 colour, 16UC1 millimetres") << "/camera/rgb/image_bgr" << "/camera/depth/image_raw" << 0.0 << 0.0 << 2e-3;
    QTest::newRow("png CompressedImage") << "/camera/rgb/image_png/compressed" << "/camera/depth/image" << 0.0 << 0.0 << 1e-6;
    // JPEG at quality 95 (OpenCV's encoder in the writer): measured 81 at worst, 2.07 on average.
    QTest::newRow("jpeg CompressedImage (quality 95)") << "/camera/rgb/image_color/compressed" << "/camera/depth/image"
                                                       << 96.0 << 2.5 << 1e-6;
  }
  void every_image_form_gives_the_frame_of_the_shared_files() {
    QFETCH(QString, rgb);
    QFETCH(QString, depth);
    QFETCH(double, maxColourGap);
    QFETCH(double, meanColourGap);
    QFETCH(double, maxPointGap);
    auto in = openRecording(tumBag_, {rgb.toStdString(), depth.toStdString(), "", ""});
    QVERIFY2(in, in ? "" : in.error().c_str());
    QCOMPARE(in->source->frameCount(), 1);
    auto frame = in->source->frame(0);
    QVERIFY2(frame, frame ? "" : frame.error().c_str());
    const Frame expected = test::tumFrame();
    QVERIFY(test::maxColourGap(*frame, expected) <= maxColourGap);
    QVERIFY(test::meanColourGap(*frame, expected) <= meanColourGap);
    const double gap = test::maxPointGap(*frame, expected);
    QVERIFY2(gap <= maxPointGap, std::to_string(gap).c_str());
    QCOMPARE(frame->K.fx, 525.0);
    QCOMPARE(frame->K.cy, 239.5);
    QCOMPARE(frame->timestampS, 1.0);
  }

  void a_mono8_colour_topic_gives_grey_pixels_with_the_same_points() {
    auto in = openRecording(tumBag_, {"/camera/rgb/image_mono", "/camera/depth/image", "", ""});
    QVERIFY(in);
    auto frame = in->source->frame(0);
    QVERIFY2(frame, frame ? "" : frame.error().c_str());
    const cv::Vec3b p = frame->bgr.at<cv::Vec3b>(100, 200);
    QVERIFY(p[0] == p[1] && p[1] == p[2]);
    QVERIFY(test::maxPointGap(*frame, test::tumFrame()) <= 1e-6);
  }

  void the_static_transform_gives_the_camera_pose() {
    auto in = document::openInput({tumBag_});
    QVERIFY(in);
    auto frame = in->source->frame(0);
    QVERIFY(frame);
    const Eigen::Vector3d t = frame->cameraToBase.translation();
    QVERIFY((t - Eigen::Vector3d(0.1, 0, 0.8)).norm() < 1e-12);
    // The optical frame's z (forward) is the base's x.
    QVERIFY((frame->cameraToBase.linear() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitX()).norm() < 1e-12);
  }

  void an_organized_cloud_topic_gives_the_frame_of_the_shared_files() {
    auto in = openRecording(tumBag_, {"", "", "", "/camera/depth_registered/points"});
    QVERIFY2(in, in ? "" : in.error().c_str());
    QCOMPARE(QString::fromStdString(in->chosen.cloud), QStringLiteral("/camera/depth_registered/points"));
    auto frame = in->source->frame(0);
    QVERIFY2(frame, frame ? "" : frame.error().c_str());
    const Frame expected = test::tumFrame();
    QCOMPARE(test::maxColourGap(*frame, expected), 0.0);
    QVERIFY(test::maxPointGap(*frame, expected) < 1e-5);
    QVERIFY(std::abs(frame->K.fx - 525.0) < 0.01 && std::abs(frame->K.cx - 319.5) < 0.01);
  }

  void a_sequence_pairs_colour_and_depth_by_time_and_follows_tf_data() {
    QTest::addColumn<bool>("compressed");
    QTest::newRow("rgb8 and 16UC1 images") << false;
    QTest::newRow("jpeg and png CompressedImages") << true;
  }
  void a_sequence_pairs_colour_and_depth_by_time_and_follows_tf() {
    QFETCH(bool, compressed);
    auto in = document::openInput({compressed ? compressedBag_ : redwoodBag_});
    QVERIFY2(in, in ? "" : in.error().c_str());
    const int frames = 5;
    QCOMPARE(in->source->frameCount(), frames);
    QVERIFY(std::abs(in->source->frameRateHz() - 30) < 1e-3);
    const auto poses = test::redwoodPoses();
    for (int i = 0; i < frames; ++i) {
      QVERIFY(std::abs(in->source->frameTimeS(i) - i / 30.0) < 1e-6);
      auto frame = in->source->frame(i);
      QVERIFY2(frame, frame ? "" : frame.error().c_str());
      const Frame expected = test::redwoodFrame(i);
      QCOMPARE(test::maxColourGap(*frame, expected), 0.0);  // the same JPEG bytes, the same decoder
      QCOMPARE(test::maxPointGap(*frame, expected), 0.0);   // millimetres as recorded
      QVERIFY((frame->cameraToBase.matrix() - poses[size_t(i)].matrix()).cwiseAbs().maxCoeff() < 1e-9);
    }
  }

  void bad_bags_are_errors_naming_the_file_and_the_record_data() {
    QTest::addColumn<QString>("file");
    QTest::addColumn<QString>("rgbTopic");
    QTest::addColumn<QString>("expected");  // in the error, besides the file's path
    QTest::newRow("truncated to half") << "truncated" << "" << "not a readable ROS 1 bag";
    QTest::newRow("not a bag at all") << "text" << "" << "not a readable ROS 1 bag";
    QTest::newRow("an image encoding the reader does not know") << "yuv" << "/camera/rgb/image_yuv"
                                                                << "/camera/rgb/image_yuv message 0: unknown image encoding 'yuv422'";
    QTest::newRow("a topic the bag does not have") << "tum" << "/camera/none" << "no topic /camera/none";
    QTest::newRow("a topic of the wrong type") << "tum" << "/camera/rgb/camera_info" << "is sensor_msgs/CameraInfo, not an image";
  }
  void bad_bags_are_errors_naming_the_file_and_the_record() {
    QFETCH(QString, file);
    QFETCH(QString, rgbTopic);
    QFETCH(QString, expected);
    std::string path = tumBag_;
    if (file == "truncated") {
      path = scratch("truncated.bag");
      test::writeTruncated(tumBag_, path, std::filesystem::file_size(tumBag_) / 2);
    } else if (file == "text") {
      path = scratch("text.bag");
      std::ofstream(path) << "#ROSBAG V2.0\nthis is no bag\n";
    } else if (file == "yuv") {
      path = scratch("yuv.bag");
      const std::string error = test::writeBag("yuv", path);
      QVERIFY2(error.empty(), error.c_str());
    }
    const std::string error = test::firstError(path, {rgbTopic.toStdString(), rgbTopic.isEmpty() ? "" : "/camera/depth/image", "", ""});
    QVERIFY2(error.find(path) != std::string::npos, error.c_str());
    QVERIFY2(error.find(expected.toStdString()) != std::string::npos, error.c_str());
  }

  // The hostile images of fuzz/regressions/image_decode/ as the colour CompressedImage of a bag
  // that python3-rosbag wrote: the frame is refused by the header check, naming the bag and the
  // message, before any decoder allocates.
  void a_hostile_compressed_image_inside_a_real_bag_is_refused_by_its_header_data() { test::hostileImageRows(); }
  void a_hostile_compressed_image_inside_a_real_bag_is_refused_by_its_header() {
    QFETCH(QString, regression);
    QFETCH(QString, reason);
    const std::string image = test::hostileImage(regression);
    QVERIFY2(!image.empty(), qPrintable(regression));
    const std::string path = scratch("hostile_" + regression.toStdString() + ".bag");
    const std::string written = test::writeBag("redwood", path, {"--frames", "1", "--compressed", "--colour-file",
                                                                 QString::fromStdString(image)});
    QVERIFY2(written.empty(), written.c_str());
    const std::string error =
        test::firstError(path, {"/camera/color/image_raw/compressed", "/camera/depth/image_rect_raw/compressed", "", ""});
    QVERIFY2(error.find(path) != std::string::npos, error.c_str());
    QVERIFY2(error.find("/camera/color/image_raw/compressed") != std::string::npos, error.c_str());
    QVERIFY2(error.find(reason.toStdString()) != std::string::npos, error.c_str());
  }
};

GW_TEST_GUILESS_MAIN(BagRecordingTest)

}  // namespace bag_recording_test

#include "bag_recording_test.moc"
