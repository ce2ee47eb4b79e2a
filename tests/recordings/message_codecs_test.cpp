// ROS 1 messages as roscpp_serialization writes them (the library is the independent writer here)
// decoded by the recordings stage: valid ones give the fields written, and a message whose
// sequence lengths are corrupt (4 G bytes of image data, 4 G cloud fields, 4 G transforms) is an
// error naming it before anything of that size is allocated, as is every truncation of a valid one.
#include "recordings/message_codecs.h"
#include "support/test_main.h"

#include <ros/serialization.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

#include <QtTest/QtTest>

#include <cstring>
#include <string>

namespace message_codecs_test {

using namespace gw;

namespace {

template <class Message>
std::string serialized(const Message& m) {
  std::string bytes(ros::serialization::serializationLength(m), '\0');
  ros::serialization::OStream stream(reinterpret_cast<std::uint8_t*>(bytes.data()), std::uint32_t(bytes.size()));
  ros::serialization::serialize(stream, m);
  return bytes;
}

void putU32(std::string& bytes, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) bytes[at + i] = char((v >> (8 * i)) & 0xff);  // ROS 1: little-endian
}

std_msgs::Header header(const char* frame) {
  std_msgs::Header h;
  h.seq = 7, h.stamp.sec = 12, h.stamp.nsec = 500000000, h.frame_id = frame;
  return h;
}

sensor_msgs::Image monoImage() {
  sensor_msgs::Image m;
  m.header = header("camera");
  m.height = 3, m.width = 4, m.encoding = "mono8", m.is_bigendian = 0, m.step = 4;
  for (int i = 0; i < 12; ++i) m.data.push_back(std::uint8_t(10 * i));
  return m;
}

// Where the length of a message's last sequence of `n` bytes starts.
std::size_t lastSequenceLength(const std::string& bytes, std::size_t n) { return bytes.size() - n - 4; }

// A sensor_msgs/Image in plain CDR as the OMG CDR rules lay it out (encapsulation 0x0000 big-endian,
// 0x0001 little-endian; each primitive aligned to its size from the end of the 4-byte header;
// strings as a uint32 length counting the NUL, then the bytes and the NUL).
struct CdrWriter {
  bool big = false;
  std::string out;
  explicit CdrWriter(bool bigEndian) : big(bigEndian) { out = std::string("\0", 1) + char(bigEndian ? 0 : 1) + std::string(2, '\0'); }
  void align(std::size_t n) {
    while ((out.size() - 4) % n) out.push_back('\0');
  }
  void u32(std::uint32_t v) {
    align(4);
    for (int i = 0; i < 4; ++i) out.push_back(char((v >> (8 * (big ? 3 - i : i))) & 0xff));
  }
  void text(const std::string& s) {
    u32(std::uint32_t(s.size() + 1));
    out += s;
    out.push_back('\0');
  }
};

std::string cdrMonoImage(bool bigEndian) {
  CdrWriter w(bigEndian);
  w.u32(12);           // stamp.sec
  w.u32(500000000);    // stamp.nanosec
  w.text("camera");    // frame_id
  w.u32(3);            // height
  w.u32(4);            // width
  w.text("mono8");     // encoding
  w.out.push_back(0);  // is_bigendian (of the pixel data; mono8 has none)
  w.u32(4);            // step
  w.u32(12);           // data: 12 bytes
  for (int i = 0; i < 12; ++i) w.out.push_back(char(10 * i));
  return w.out;
}

}  // namespace

class MessageCodecsTest : public QObject {
  Q_OBJECT

 private slots:
  // A CDR sequence declaring more elements than bytes are left is refused at its count, before a
  // single element is read (the error names the byte where the count ends).
  void a_cdr_count_past_the_message_is_refused_where_it_is_declared() {
    CdrWriter w(false);
    w.u32(100);                      // 100 transforms...
    w.out += std::string(32, '\0');  // ...in 32 bytes
    QCOMPARE(w.out.size(), std::size_t(40));
    const auto tf = recordings::decodeTransformsMessage("cdr", w.out, "tf.cdr");
    QVERIFY(!tf.ok());
    QCOMPARE(tf.error(), std::string("tf.cdr: the CDR TFMessage is truncated or corrupt (at byte 8 of 40)"));
  }

  void a_cdr_image_reads_the_same_in_either_byte_order() {
    for (const bool big : {false, true}) {
      const auto m = recordings::decodeImageMessage("cdr", false, cdrMonoImage(big), "image.cdr");
      QVERIFY2(m.ok(), m.ok() ? "" : m.error().c_str());
      QCOMPARE(m->header.frameId, std::string("camera"));
      QVERIFY(std::abs(m->header.stampS - 12.5) < 1e-9);
      QCOMPARE(m->image.rows, 3);
      QCOMPARE(m->image.cols, 4);
      QCOMPARE(int(m->image.at<std::uint8_t>(2, 3)), 110);
      QCOMPARE(int(m->image.at<std::uint8_t>(1, 0)), 40);
    }
    // An encapsulation other than plain CDR is refused with its bytes named.
    std::string xcdr2 = cdrMonoImage(false);
    xcdr2[1] = 0x07;
    const auto bad = recordings::decodeImageMessage("cdr", false, xcdr2, "image.cdr");
    QVERIFY(!bad.ok());
    QVERIFY2(bad.error().find("image.cdr: unknown CDR encapsulation 0x0007") == 0, bad.error().c_str());
  }

  void a_valid_ros1_image_gives_the_pixels_and_header_written() {
    auto image = recordings::decodeImageMessage("ros1", false, serialized(monoImage()), "test.bag #1");
    QVERIFY2(image, image ? "" : image.error().c_str());
    QCOMPARE(image->image.rows, 3);
    QCOMPARE(image->image.cols, 4);
    QCOMPARE(int(image->image.at<std::uint8_t>(2, 3)), 110);
    QCOMPARE(QString::fromStdString(image->header.frameId), QStringLiteral("camera"));
    QCOMPARE(image->header.stampS, 12.5);
  }

  void an_image_declaring_4g_bytes_of_data_is_refused_before_they_are_allocated() {
    std::string bytes = serialized(monoImage());
    putU32(bytes, lastSequenceLength(bytes, 12), 0xffffffffu);
    auto image = recordings::decodeImageMessage("ros1", false, bytes, "test.bag #2");
    QVERIFY(!image);
    QVERIFY2(image.error().find("test.bag #2") != std::string::npos, image.error().c_str());
    // The library alone would allocate the 4 GB and then report a buffer overrun.
    QVERIFY2(image.error().find("declares more elements than the message holds bytes") != std::string::npos,
             image.error().c_str());
  }

  void a_cloud_declaring_4g_fields_and_a_tf_message_declaring_4g_transforms_are_refused() {
    sensor_msgs::PointCloud2 cloud;
    cloud.header = header("lidar");
    cloud.height = 1, cloud.width = 0, cloud.point_step = 12, cloud.row_step = 0;
    std::string bytes = serialized(cloud);
    // After the header (4 + 8 + 4 + 5 bytes) come height and width, then the fields' count.
    const std::size_t fieldsAt = 4 + 8 + 4 + std::strlen("lidar") + 4 + 4;
    putU32(bytes, fieldsAt, 0xffffffffu);
    auto decoded = recordings::decodeCloudMessage("ros1", bytes, "cloud.bag #3");
    QVERIFY(!decoded);
    QVERIFY2(decoded.error().find("declares more elements") != std::string::npos, decoded.error().c_str());

    tf2_msgs::TFMessage tf;
    bytes = serialized(tf);  // just the transforms' count
    QCOMPARE(bytes.size(), std::size_t(4));
    putU32(bytes, 0, 0xffffffffu);
    auto transforms = recordings::decodeTransformsMessage("ros1", bytes, "tf.bag #4");
    QVERIFY(!transforms);
    QVERIFY2(transforms.error().find("declares more elements") != std::string::npos, transforms.error().c_str());
  }

  void every_truncation_of_a_valid_camera_info_is_an_error_and_the_whole_one_decodes() {
    sensor_msgs::CameraInfo info;
    info.header = header("camera");
    info.height = 480, info.width = 640, info.distortion_model = "plumb_bob";
    info.D = {0.1, -0.2, 0.0, 0.0, 0.05};
    info.K = {525.0, 0, 319.5, 0, 525.0, 239.5, 0, 0, 1};
    const std::string bytes = serialized(info);
    auto whole = recordings::decodeCameraInfoMessage("ros1", bytes, "info");
    QVERIFY2(whole, whole ? "" : whole.error().c_str());
    QCOMPARE(whole->K.width, 640);
    QCOMPARE(whole->K.fx, 525.0);
    for (std::size_t n = 0; n < bytes.size(); ++n) {
      auto cut = recordings::decodeCameraInfoMessage("ros1", bytes.substr(0, n), "info");
      QVERIFY2(!cut, qPrintable(QStringLiteral("%1 of %2 bytes decoded").arg(n).arg(bytes.size())));
    }
  }
};

GW_TEST_GUILESS_MAIN(MessageCodecsTest)

}  // namespace message_codecs_test

#include "message_codecs_test.moc"
