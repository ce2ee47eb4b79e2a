// Inputs sized to make the process allocate gigabytes are refused with a message first: a tiny
// CameraInfo declaring 20000 x 20000 beside a one-point cloud, a PLY header whose element count
// times its properties' bytes exceeds the file (binary and ASCII), while honest small files still
// read.
#include "sensors/cloud_blob.h"
#include "support/scratch.h"
#include "support/test_main.h"
#include "transport/ros_messages.h"

#include <QtTest>

#include <filesystem>
#include <fstream>

namespace hostile_input_test {

using namespace gw;
using nlohmann::json;

namespace {

const std::string kTmp = gw::test::scratchDir();

std::string write(const std::string& name, const std::string& bytes) {
  std::filesystem::create_directories(kTmp);
  const std::string path = kTmp + "/" + name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

json cameraInfo(int w, int h) {
  return {{"header", {{"frame_id", "camera"}}},
          {"width", w},
          {"height", h},
          {"k", {500.0, 0.0, w / 2.0, 0.0, 500.0, h / 2.0, 0.0, 0.0, 1.0}}};
}

pcl::PCLPointCloud2 onePoint() {
  pcl::PCLPointCloud2 c;
  c.width = 1, c.height = 1, c.point_step = 12, c.row_step = 12;
  for (std::uint32_t i = 0; i < 3; ++i) {
    pcl::PCLPointField f;
    f.name = std::string(1, char('x' + i));
    f.offset = 4 * i;
    f.datatype = pcl::PCLPointField::FLOAT32;
    f.count = 1;
    c.fields.push_back(f);
  }
  const float xyz[3] = {0.0f, 0.0f, 1.0f};
  c.data.assign(reinterpret_cast<const std::uint8_t*>(xyz), reinterpret_cast<const std::uint8_t*>(xyz) + 12);
  return c;
}

}  // namespace

class HostileInputTest : public QObject {
  Q_OBJECT

 private slots:
  void a_camera_info_declaring_20000_by_20000_is_refused();
  void a_one_point_cloud_is_not_projected_into_a_huge_image();
  void an_honest_camera_info_and_cloud_still_make_a_frame();
  void a_ply_header_claiming_more_than_the_file_holds_is_refused_data();
  void a_ply_header_claiming_more_than_the_file_holds_is_refused();
};

void HostileInputTest::a_camera_info_declaring_20000_by_20000_is_refused() {
  const auto info = transport::decodeCameraInfo(cameraInfo(20000, 20000), "/camera_info");
  QVERIFY(!info.ok());
  QVERIFY2(info.error().find("20000x20000") != std::string::npos, info.error().c_str());
}

void HostileInputTest::a_one_point_cloud_is_not_projected_into_a_huge_image() {
  Intrinsics K{500, 500, 10000, 10000, 20000, 20000};
  const auto frame = transport::cloudFrame(onePoint(), &K, "/points");
  QVERIFY(!frame.ok());
  QVERIFY2(frame.error().find("more than the 64 MP") != std::string::npos, frame.error().c_str());
}

void HostileInputTest::an_honest_camera_info_and_cloud_still_make_a_frame() {
  const auto info = transport::decodeCameraInfo(cameraInfo(64, 48), "/camera_info");
  QVERIFY2(info.ok(), info.ok() ? "" : info.error().c_str());
  const auto frame = transport::cloudFrame(onePoint(), &info->K, "/points");
  QVERIFY2(frame.ok(), frame.ok() ? "" : frame.error().c_str());
  QCOMPARE(frame->bgr.cols, 64);
}

void HostileInputTest::a_ply_header_claiming_more_than_the_file_holds_is_refused_data() {
  QTest::addColumn<QString>("format");
  QTest::addColumn<int>("vertices");     // declared
  QTest::addColumn<int>("properties");   // float properties per vertex
  QTest::addColumn<int>("bodyBytes");    // what follows the header
  QTest::addColumn<bool>("refused");
  // The count alone fits the file (it is less than the file's bytes); count x 4 bytes x
  // properties does not.
  QTest::newRow("binary: 1000 vertices of 100 floats in 2000 bytes") << "binary_little_endian" << 1000 << 100 << 2000 << true;
  QTest::newRow("binary: 300 vertices of 3 floats in 3600 bytes") << "binary_little_endian" << 300 << 3 << 3600 << false;
  QTest::newRow("ascii: 1000 vertices of 50 values in 3000 bytes") << "ascii" << 1000 << 50 << 3000 << true;
}

void HostileInputTest::a_ply_header_claiming_more_than_the_file_holds_is_refused() {
  QFETCH(QString, format);
  QFETCH(int, vertices);
  QFETCH(int, properties);
  QFETCH(int, bodyBytes);
  QFETCH(bool, refused);
  std::string header = "ply\nformat " + format.toStdString() + " 1.0\nelement vertex " + std::to_string(vertices) + "\n";
  const char* names[] = {"x", "y", "z"};
  for (int i = 0; i < properties; ++i)
    header += "property float " + (i < 3 ? std::string(names[i]) : "p" + std::to_string(i)) + "\n";
  header += "end_header\n";
  std::string body;
  if (format == "ascii") {
    while (int(body.size()) + 6 <= bodyBytes) body += "0.5 1\n";
    body.resize(std::size_t(bodyBytes), ' ');
  } else {
    body.assign(std::size_t(bodyBytes), '\0');
  }
  const std::string path = write("hostile.ply", header + body);
  const auto blob = sensors::readPlyBlob(path, 1u << 30);
  if (refused) {
    QVERIFY(!blob.ok());
    QVERIFY2(blob.error().find("after the header hold") != std::string::npos, blob.error().c_str());
  } else {
    QVERIFY2(blob.ok(), blob.ok() ? "" : blob.error().c_str());
    QCOMPARE(int(blob->width * blob->height), vertices);
  }
}

GW_TEST_GUILESS_MAIN(HostileInputTest)

}  // namespace hostile_input_test

#include "hostile_input_test.moc"
