// ROS 2 MCAP recordings written by the reference TypeScript implementation (@mcap/core, CDR by
// @foxglove/rosmsg2-serialization; tests/recordings/write_mcap.js) from the shared Redwood
// frames, in zstd, lz4 and uncompressed chunks: the frames equal those of the shared files, the
// camera pose follows /tf, and bad files (truncated, a chunk whose CRC is wrong, an unknown
// chunk compression or message encoding) are errors naming the file and the record; a hostile
// image as the colour CompressedImage is refused by its header check, naming file and topic.
#include "document/input_source.h"
#include "support/peers.h"
#include "support/recording_writers.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

#include <filesystem>
#include <fstream>
#include <map>

namespace mcap_recording_test {

using namespace gw;
using test::openRecording;
using test::scratch;

namespace {

// The file offset of the first record with this opcode (after the magic), or 0.
std::uint64_t firstRecord(const std::string& path, std::uint8_t opcode) {
  std::ifstream in(path, std::ios::binary);
  std::uint64_t at = 8;
  for (;;) {
    in.seekg(std::streamoff(at));
    char head[9];
    if (!in.read(head, 9)) return 0;
    std::uint64_t length;
    std::memcpy(&length, head + 1, 8);
    if (std::uint8_t(head[0]) == opcode) return at;
    at += 9 + length;
  }
}

}  // namespace

class McapRecordingTest : public QObject {
  Q_OBJECT
  std::map<std::string, std::string> files_;  // by chunk compression

 private slots:
  void initTestCase() {
    GW_REQUIRE_PEER(test::missingPeer("@mcap/core"));
    std::filesystem::create_directories(scratch(""));
    for (const char* compression : {"zstd", "lz4", "none", "brotli"}) {
      const std::string path = scratch(std::string("redwood_") + compression + ".mcap");
      const std::string error = test::writeMcap(path, compression);
      QVERIFY2(error.empty(), error.c_str());
      files_[compression] = path;
    }
  }

  void an_mcap_file_is_a_recording_and_lists_its_channels() {  // as written by write_mcap.js
    auto in = document::openInput({files_["zstd"]});
    QVERIFY2(in, in ? "" : in.error().c_str());
    QCOMPARE(QString::fromStdString(in->kind), QStringLiteral("recording"));
    QCOMPARE(int(in->topics.size()), 8);
    for (const auto& t : in->topics)
      if (t.topic == "/camera/depth/points") QCOMPARE(QString::fromStdString(t.type), QStringLiteral("sensor_msgs/msg/PointCloud2"));
    // The protobuf channel is not chosen: its encoding is not one the reader decodes.
    QCOMPARE(QString::fromStdString(in->chosen.rgb), QStringLiteral("/camera/color/image_raw"));
    QCOMPARE(QString::fromStdString(in->chosen.depth), QStringLiteral("/camera/depth/image_float"));
  }

  void every_compression_and_image_form_gives_the_frames_of_the_shared_files_data() {
    QTest::addColumn<QString>("compression");
    QTest::addColumn<QString>("rgb");
    QTest::addColumn<QString>("depth");
    for (const char* c : {"zstd", "lz4", "none"}) {  // (the lz4 file has no cloud: see write_mcap.js)
      QTest::addRow("%s chunks, rgb8 and 16UC1", c) << c << "/camera/color/image_raw" << "/camera/depth/image_rect_raw";
      QTest::addRow("%s chunks, jpeg and 32FC1", c) << c << "/camera/color/image_raw/compressed" << "/camera/depth/image_float";
    }
  }
  void every_compression_and_image_form_gives_the_frames_of_the_shared_files() {
    QFETCH(QString, compression);
    QFETCH(QString, rgb);
    QFETCH(QString, depth);
    auto in = openRecording(files_[compression.toStdString()], {rgb.toStdString(), depth.toStdString(), "", ""});
    QVERIFY2(in, in ? "" : in.error().c_str());
    QCOMPARE(in->source->frameCount(), 5);
    QCOMPARE(QString::fromStdString(in->chosen.info), QStringLiteral("/camera/color/camera_info"));
    const auto poses = test::redwoodPoses();
    for (int i = 0; i < 5; ++i) {
      auto frame = in->source->frame(i);
      QVERIFY2(frame, frame ? "" : frame.error().c_str());
      const Frame expected = test::redwoodFrame(i);
      QCOMPARE(test::maxColourGap(*frame, expected), 0.0);
      // 32FC1 holds millimetres / 1000 as float: the same metres to float rounding.
      QVERIFY(test::maxPointGap(*frame, expected) < 1e-6);
      QVERIFY(std::abs(frame->timestampS - (10 + i / 30.0)) < 1e-6);
      QVERIFY((frame->cameraToBase.matrix() - poses[size_t(i)].matrix()).cwiseAbs().maxCoeff() < 1e-9);
    }
  }

  void an_organized_cloud_channel_gives_the_frames_of_the_shared_files() {
    auto in = openRecording(files_["zstd"], {"", "", "", "/camera/depth/points"});
    QVERIFY2(in, in ? "" : in.error().c_str());
    auto frame = in->source->frame(2);
    QVERIFY2(frame, frame ? "" : frame.error().c_str());
    const Frame expected = test::redwoodFrame(2);
    QCOMPARE(test::maxColourGap(*frame, expected), 0.0);
    QVERIFY(test::maxPointGap(*frame, expected) < 1e-5);
  }

  void bad_files_are_errors_naming_the_file_and_the_record_data() {
    QTest::addColumn<QString>("damage");
    QTest::addColumn<QString>("rgbTopic");
    QTest::addColumn<QString>("expected");
    QTest::newRow("truncated in the data section") << "truncate-half" << "" << ") is truncated: it declares ";
    QTest::newRow("truncated in the summary") << "truncate-tail" << "" << "truncated: the file does not end with the MCAP magic";
    QTest::newRow("a chunk with a wrong CRC") << "flip-chunk" << "" << "(Chunk at byte ";
    QTest::newRow("an unknown chunk compression") << "brotli" << "" << "unknown chunk compression 'brotli'";
    QTest::newRow("an unknown message encoding") << "" << "/camera/color/image_protobuf"
                                                 << "/camera/color/image_protobuf message 0: unknown message encoding 'protobuf'";
  }
  void bad_files_are_errors_naming_the_file_and_the_record() {
    QFETCH(QString, damage);
    QFETCH(QString, rgbTopic);
    QFETCH(QString, expected);
    const std::string good = files_["none"];
    std::string path = good;
    if (damage == "truncate-half") {
      path = scratch("half.mcap");
      test::writeTruncated(good, path, std::filesystem::file_size(good) / 2);
    } else if (damage == "truncate-tail") {
      path = scratch("tail.mcap");
      test::writeTruncated(good, path, std::filesystem::file_size(good) - 20);
    } else if (damage == "flip-chunk") {
      path = scratch("flipped.mcap");
      const std::uint64_t chunk = firstRecord(good, 0x06);
      QVERIFY(chunk > 0);
      test::writeFlipped(good, path, chunk + 2000);  // inside the first chunk's records
    } else if (damage == "brotli") {
      path = files_["brotli"];
    }
    const std::string error = test::firstError(path, {rgbTopic.toStdString(), rgbTopic.isEmpty() ? "" : "/camera/depth/image_rect_raw", "", ""});
    QVERIFY2(error.find(path) != std::string::npos, error.c_str());
    QVERIFY2(error.find(expected.toStdString()) != std::string::npos, error.c_str());
    if (damage == "flip-chunk") QVERIFY2(error.find("CRC mismatch") != std::string::npos, error.c_str());
  }

  // The hostile images of fuzz/regressions/image_decode/ as the colour CompressedImage of an MCAP
  // file that @mcap/core wrote: the frame is refused by the header check, naming the file and the
  // topic, before any decoder allocates (the rows of test::hostileImageRows, as for bags).
  void a_hostile_compressed_image_inside_a_real_mcap_file_is_refused_by_its_header_data() { test::hostileImageRows(); }
  void a_hostile_compressed_image_inside_a_real_mcap_file_is_refused_by_its_header() {
    QFETCH(QString, regression);
    QFETCH(QString, reason);
    const std::string image = test::hostileImage(regression);
    QVERIFY2(!image.empty(), qPrintable(regression));
    const std::string path = scratch("hostile_" + regression.toStdString() + ".mcap");
    const std::string written =
        test::writeMcap(path, "zstd", {"--frames", "1", "--colour-file", QString::fromStdString(image)});
    QVERIFY2(written.empty(), written.c_str());
    const std::string error =
        test::firstError(path, {"/camera/color/image_raw/compressed", "/camera/depth/image_rect_raw", "", ""});
    qInfo("%s", error.c_str());
    QVERIFY2(error.find(path) != std::string::npos, error.c_str());
    QVERIFY2(error.find("/camera/color/image_raw/compressed") != std::string::npos, error.c_str());
    QVERIFY2(error.find(reason.toStdString()) != std::string::npos, error.c_str());
  }
};

GW_TEST_GUILESS_MAIN(McapRecordingTest)

}  // namespace mcap_recording_test

#include "mcap_recording_test.moc"
