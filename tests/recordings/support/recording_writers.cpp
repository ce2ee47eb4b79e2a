// Runs the independent recording writers and reads the shared frames (see the header).
#include "recording_writers.h"

#include "support/peers.h"
#include "support/scratch.h"
#include "sensors/rgbd_input.h"

#include <QProcess>
#include <QtTest/QtTest>
#include <QProcessEnvironment>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>

namespace gw::test {
namespace {

const Intrinsics kK{525.0, 525.0, 319.5, 239.5, 0, 0};

std::string run(const QString& program, const QStringList& args, const QProcessEnvironment& env) {
  QProcess p;
  p.setProcessEnvironment(env);
  p.setProcessChannelMode(QProcess::MergedChannels);
  p.start(program, args);
  if (!p.waitForFinished(300000) || p.exitStatus() != QProcess::NormalExit || p.exitCode() != 0)
    return program.toStdString() + " " + args.join(' ').toStdString() + " failed: " +
           p.readAll().toStdString();
  return {};
}

std::string redwoodFile(const char* folder, int index, const char* ext) {
  char name[32];
  std::snprintf(name, sizeof name, "/%05d.%s", index, ext);
  return std::string(GW_DATA_DIR) + "/redwood_livingroom/" + folder + name;
}

}  // namespace

std::string scratch(const std::string& name) { return scratchRoot() + "/" + name; }

void hostileImageRows() {
  QTest::addColumn<QString>("regression");
  QTest::addColumn<QString>("reason");
  QTest::newRow("a JPEG declaring 32000 x 32000") << "jpeg_frame_32000_square.bin" << "more than 8192 x 8192";
  QTest::newRow("FF 00 before the frame header") << "jpeg_stuffed_zero_hides_huge_frame.bin" << "bytes could hold";
  QTest::newRow("a TIFF's second directory") << "tiff_second_directory_huge.bin" << "broken image";
  QTest::newRow("a PNG beyond its bytes") << "png_more_than_it_holds.bin" << "bytes could hold";
  QTest::newRow("NITF, which OpenCV hands to GDAL") << "nitf_opened_by_gdal.bin" << "a NITF image: not a format Groundwork reads";
  QTest::newRow("FF D8 FE with DICM at 128, GDCM's") << "jpeg_without_third_ff_reaches_gdcm.bin"
                                                     << "a DICOM image: not a format Groundwork reads";
}

std::string hostileImage(const QString& regression) {
  std::ifstream in(std::string(GW_SOURCE_DIR) + "/fuzz/regressions/image_decode/" + regression.toStdString(),
                   std::ios::binary);
  const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (bytes.size() < 2) return {};
  const std::string image = scratch("hostile_" + regression.toStdString());
  std::ofstream(image, std::ios::binary) << bytes.substr(1);  // byte 0 is the fuzz harness's
  return image;
}

Result<document::OpenedInput> openRecording(const std::string& path, sensors::TopicChoice topics) {
  sensors::FormatOptions options;
  options.topics = std::move(topics);
  return document::openInput({path}, options);
}

std::string firstError(const std::string& path, sensors::TopicChoice topics) {
  auto in = openRecording(path, std::move(topics));
  if (!in) return in.error();
  auto frame = in->source->frame(0);
  return frame ? std::string() : frame.error();
}

std::string writeBag(const std::string& kind, const std::string& out, const QStringList& extra) {
  // Debian's python3-rosbag is installed for the system interpreter, not for a pyenv on PATH.
  return run(QStringLiteral("/usr/bin/python3"),
             QStringList{QStringLiteral(GW_SOURCE_DIR "/tests/recordings/write_bag.py"),
                         QString::fromStdString(kind), QString::fromStdString(out),
                         QStringLiteral(GW_DATA_DIR)} +
                 extra,
             QProcessEnvironment::systemEnvironment());
}

std::string writeMcap(const std::string& out, const std::string& compression, const QStringList& extra) {
  if (auto why = missingPeer("@mcap/core"); !why.empty()) return why;
  const std::string raw = out + ".raw";
  std::filesystem::create_directories(raw);
  for (int i = 0; i < 5; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%05d", i);
    cv::Mat rgb;
    cv::cvtColor(cv::imread(redwoodFile("color", i, "jpg"), cv::IMREAD_COLOR), rgb, cv::COLOR_BGR2RGB);
    const cv::Mat depth = cv::imread(redwoodFile("depth", i, "png"), cv::IMREAD_UNCHANGED);
    std::ofstream(raw + "/color_" + name + ".rgb", std::ios::binary)
        .write(reinterpret_cast<const char*>(rgb.data), std::streamsize(rgb.total() * rgb.elemSize()));
    std::ofstream(raw + "/depth_" + name + ".u16", std::ios::binary)
        .write(reinterpret_cast<const char*>(depth.data), std::streamsize(depth.total() * depth.elemSize()));
  }
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.insert("NODE_PATH", QString::fromStdString(peersDir() + "/node_modules"));
  return run(QString::fromStdString(nodeExecutable()),
             QStringList{QStringLiteral(GW_SOURCE_DIR "/tests/recordings/write_mcap.js"),
                         QString::fromStdString(out), QStringLiteral(GW_DATA_DIR), QString::fromStdString(raw),
                         QStringLiteral("--compression"), QString::fromStdString(compression)} + extra,
             env);
}

Frame tumFrame() {
  return sensors::loadRgbd(GW_DATA_DIR "/tum/TUM_color.png", GW_DATA_DIR "/tum/TUM_depth.png", 5000, kK).value();
}

Frame redwoodFrame(int index) {
  return sensors::loadRgbd(redwoodFile("color", index, "jpg"), redwoodFile("depth", index, "png"), 1000, kK).value();
}

std::vector<Eigen::Isometry3d> redwoodPoses() {
  std::ifstream in(GW_DATA_DIR "/redwood_livingroom/trajectory.log");
  std::vector<Eigen::Isometry3d> poses;
  int a, b, c;
  while (in >> a >> b >> c) {
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r)
      for (int k = 0; k < 4; ++k) in >> m(r, k);
    poses.emplace_back(m);
  }
  return poses;
}

double maxPointGap(const Frame& a, const Frame& b) {
  const double inf = std::numeric_limits<double>::infinity();
  if (a.xyz.size() != b.xyz.size()) return inf;
  double gap = 0;
  for (int v = 0; v < a.xyz.rows; ++v)
    for (int u = 0; u < a.xyz.cols; ++u) {
      const cv::Vec3f p = a.xyz.at<cv::Vec3f>(v, u), q = b.xyz.at<cv::Vec3f>(v, u);
      if (std::isfinite(p[2]) != std::isfinite(q[2])) return inf;
      if (!std::isfinite(p[2])) continue;
      for (int k = 0; k < 3; ++k) gap = std::max(gap, double(std::abs(p[k] - q[k])));
    }
  return gap;
}

double maxColourGap(const Frame& a, const Frame& b) {
  if (a.bgr.size() != b.bgr.size() || a.bgr.type() != b.bgr.type())
    return std::numeric_limits<double>::infinity();
  return cv::norm(a.bgr, b.bgr, cv::NORM_INF);
}

double meanColourGap(const Frame& a, const Frame& b) {
  if (a.bgr.size() != b.bgr.size() || a.bgr.type() != b.bgr.type())
    return std::numeric_limits<double>::infinity();
  return cv::norm(a.bgr, b.bgr, cv::NORM_L1) / double(a.bgr.total() * a.bgr.channels());
}

void writeTruncated(const std::string& path, const std::string& out, std::uint64_t bytes) {
  std::ifstream in(path, std::ios::binary);
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(out, std::ios::binary).write(data.data(), std::streamsize(std::min<std::uint64_t>(bytes, data.size())));
}

void writeFlipped(const std::string& path, const std::string& out, std::uint64_t at) {
  std::ifstream in(path, std::ios::binary);
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (at < data.size()) data[at] = char(~data[at]);
  std::ofstream(out, std::ios::binary).write(data.data(), std::streamsize(data.size()));
}

}  // namespace gw::test
