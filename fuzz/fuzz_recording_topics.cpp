// Recording topic pairing and tf chains: what RecordingSource makes of a recording's topics
// (chooseTopics: colour, depth, camera info, cloud by type and name, or as asked; colour paired
// with the nearest depth message in time and the nearest camera info) and of its /tf and
// /tf_static messages (the chain from an image's frame_id up to the root, with cycles, missing
// parents, NaN and zero quaternions). The input describes a recording held in memory: its topics
// (type, one of several names, message times) and each message (well-formed ROS 1 images, camera
// infos, clouds and TF messages built from the input's numbers, or the input's raw bytes); then
// RecordingSource::create and the first frames, through the ROS 1 decoders.
#include "fuzz_support.h"
#include "recordings/recording.h"
#include "recordings/recording_source.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

namespace {

class Ros1Writer {
 public:
  void u8(std::uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void f64(double v) {
    char b[8];
    std::memcpy(b, &v, 8);
    out_.append(b, 8);
  }
  void f32(float v) {
    char b[4];
    std::memcpy(b, &v, 4);
    out_.append(b, 4);
  }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    out_ += s;
  }
  void header(std::uint32_t sec, std::uint32_t nsec, const std::string& frame) {
    u32(0), u32(sec), u32(nsec), str(frame);
  }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

const char* kTfFrames[] = {"camera_rgb_optical_frame", "camera_link", "base_link", "world", "map", "odom", "", "camera_rgb_optical_frame"};

// A number from one byte: small values, a few special ones.
double steeredNumber(gw::fuzz::Bytes& in) {
  const std::uint8_t b = in.byte();
  switch (b) {
    case 0xFF: return std::numeric_limits<double>::quiet_NaN();
    case 0xFE: return std::numeric_limits<double>::infinity();
    case 0xFD: return 1e300;
    default: return (static_cast<int>(b) - 128) / 64.0;
  }
}

struct MemoryTopic {
  gw::recordings::RecordedTopic recorded;
  std::vector<std::string> messages;
};

std::string imageMessage(gw::fuzz::Bytes& in, bool depth, std::uint32_t sec, std::uint32_t nsec) {
  static const char* colour[] = {"rgb8", "bgr8", "mono8", "rgba8", "bgra8", "yuv422", "16UC1", "32FC1"};
  static const char* depths[] = {"16UC1", "32FC1", "mono16", "8UC1", "rgb8", "16UC1", "32FC1", "16SC1"};
  Ros1Writer w;
  const std::uint32_t width = 1 + in.byte() % 6, height = 1 + in.byte() % 5;
  const std::string encoding = (depth ? depths : colour)[in.byte() % 8];
  w.header(sec, nsec, kTfFrames[in.byte() % 8]);
  w.u32(height), w.u32(width), w.str(encoding), w.u8(0);
  const std::uint32_t bpp = encoding == "32FC1" || encoding == "rgba8" || encoding == "bgra8" ? 4
                            : encoding == "rgb8" || encoding == "bgr8"                        ? 3
                            : encoding.find("16") != std::string::npos || encoding == "yuv422" ? 2
                                                                                              : 1;
  const std::uint8_t shape = in.byte();
  const std::uint32_t step = width * bpp + (shape & 1 ? 0 : shape % 5);
  w.u32(step);
  const std::uint32_t bytes = (shape & 2) ? step * height : step * height / 2;
  std::string data(bytes, '\0');
  for (auto& c : data) c = static_cast<char>(in.byte());
  w.str(data);
  return w.take();
}

std::string cameraInfoMessage(gw::fuzz::Bytes& in, std::uint32_t sec, std::uint32_t nsec) {
  Ros1Writer w;
  w.header(sec, nsec, kTfFrames[in.byte() % 8]);
  w.u32(1 + in.byte() % 8), w.u32(1 + in.byte() % 8);
  static const char* models[] = {"plumb_bob", "rational_polynomial", "", "equidistant"};
  w.str(models[in.byte() % 4]);
  const std::uint32_t d = in.byte() % 9;
  w.u32(d);
  for (std::uint32_t i = 0; i < d; ++i) w.f64(steeredNumber(in) / 10);
  const double fx = 1 + in.byte(), fy = 1 + in.byte();
  const double K[9] = {fx, 0, 3, 0, fy, 2, 0, 0, 1};
  for (double k : K) w.f64(k);
  for (int i = 0; i < 9; ++i) w.f64(i % 4 == 0 ? 1 : 0);
  for (int i = 0; i < 12; ++i) w.f64(i == 0 ? fx : i == 5 ? fy : i == 10 ? 1 : 0);
  w.u32(0), w.u32(0);
  for (int i = 0; i < 4; ++i) w.u32(0);
  w.u8(0);
  return w.take();
}

std::string cloudMessage(gw::fuzz::Bytes& in, std::uint32_t sec, std::uint32_t nsec) {
  Ros1Writer w;
  w.header(sec, nsec, kTfFrames[in.byte() % 8]);
  const std::uint32_t width = in.byte() % 8, height = 1 + in.byte() % 2;
  w.u32(height), w.u32(width);
  w.u32(3);
  const char* names[] = {"x", "y", "z"};
  for (std::uint32_t i = 0; i < 3; ++i) w.str(names[i]), w.u32(4 * i), w.u8(7), w.u32(1);
  w.u8(0), w.u32(12), w.u32(12 * width);
  const std::uint32_t points = in.byte() & 1 ? width * height : width;
  w.u32(12 * points);
  for (std::uint32_t i = 0; i < 3 * points; ++i) w.f32(static_cast<float>(steeredNumber(in)));
  w.u8(in.byte() & 1);
  return w.take();
}

std::string transformsMessage(gw::fuzz::Bytes& in, std::uint32_t sec, std::uint32_t nsec) {
  Ros1Writer w;
  const std::uint32_t n = in.byte() % 4;
  w.u32(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    w.header(sec, nsec, kTfFrames[in.byte() % 8]);
    w.str(kTfFrames[in.byte() % 8]);
    for (int k = 0; k < 3; ++k) w.f64(steeredNumber(in));
    const std::uint8_t q = in.byte();
    if (q < 0x40) w.f64(0), w.f64(0), w.f64(0), w.f64(1);
    else if (q < 0x48) w.f64(0), w.f64(0), w.f64(0), w.f64(0);
    else for (int k = 0; k < 4; ++k) w.f64(steeredNumber(in));
  }
  return w.take();
}

class MemoryRecording : public gw::recordings::Recording {
 public:
  explicit MemoryRecording(std::vector<MemoryTopic> topics) : all_(std::move(topics)) {
    for (const auto& t : all_) topics_.push_back(t.recorded);
  }
  const std::string& path() const override { return path_; }
  std::string formatName() const override { return "memory"; }
  const std::vector<gw::recordings::RecordedTopic>& topics() const override { return topics_; }
  gw::Result<std::string> message(std::size_t topic, std::size_t index) override {
    if (topic >= all_.size() || index >= all_[topic].messages.size())
      return gw::makeError(recordName(topic, index) + ": no such message");
    return all_[topic].messages[index];
  }

 private:
  std::string path_ = "memory.bag";
  std::vector<MemoryTopic> all_;
  std::vector<gw::recordings::RecordedTopic> topics_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using gw::recordings::MessageKind;
  struct Kind {
    const char* type;
    MessageKind kind;
    const char* names[3];
  };
  static const Kind kinds[] = {
      {"sensor_msgs/Image", MessageKind::Image, {"/camera/rgb/image_color", "/camera/rgb/image_raw", "/kinect/image"}},
      {"sensor_msgs/Image", MessageKind::Image, {"/camera/depth/image", "/camera/depth_registered/image_raw", "/depth"}},
      {"sensor_msgs/CompressedImage", MessageKind::CompressedImage, {"/camera/rgb/image_color/compressed", "/camera/depth/image/compressed", "/c"}},
      {"sensor_msgs/CameraInfo", MessageKind::CameraInfo, {"/camera/rgb/camera_info", "/camera/depth/camera_info", "/info"}},
      {"tf2_msgs/TFMessage", MessageKind::Transforms, {"/tf", "/tf_static", "/tf"}},
      {"tf2_msgs/TFMessage", MessageKind::Transforms, {"/tf_static", "/tf", "/tf_static"}},
      {"sensor_msgs/PointCloud2", MessageKind::PointCloud2, {"/points", "/velodyne_points", "/camera/depth/points"}},
      {"std_msgs/String", MessageKind::Other, {"/chatter", "/camera/rgb/image_color", "/tf"}}};
  gw::fuzz::Bytes in(data, size);
  std::vector<MemoryTopic> topics;
  const int count = 1 + in.byte() % 6;
  for (int t = 0; t < count && in.left(); ++t) {
    const std::uint8_t sel = in.byte();
    const Kind& k = kinds[sel % 8];
    MemoryTopic topic;
    topic.recorded.info.topic = k.names[(sel >> 3) % 3];
    topic.recorded.info.type = k.type;
    topic.recorded.kind = k.kind;
    topic.recorded.encoding = (sel & 0x80) ? "cdr" : "ros1";
    const int messages = in.byte() % 6;
    std::int64_t ns = 1'000'000'000;
    for (int m = 0; m < messages; ++m) {
      ns += static_cast<std::int64_t>(in.u16()) * 100'000;  // up to 6.5 s apart, often within 20 ms
      topic.recorded.timesNs.push_back(ns);
      const auto sec = static_cast<std::uint32_t>(ns / 1'000'000'000), nsec = static_cast<std::uint32_t>(ns % 1'000'000'000);
      const std::uint8_t form = in.byte();
      std::string bytes;
      if (form < 0x20) bytes = in.text(96);  // raw: whatever the input says
      else if (k.kind == MessageKind::Image) bytes = imageMessage(in, sel % 8 == 1, sec, nsec);
      else if (k.kind == MessageKind::CameraInfo) bytes = cameraInfoMessage(in, sec, nsec);
      else if (k.kind == MessageKind::Transforms) bytes = transformsMessage(in, sec, nsec);
      else if (k.kind == MessageKind::PointCloud2) bytes = cloudMessage(in, sec, nsec);
      else bytes = in.text(64);
      topic.messages.push_back(std::move(bytes));
    }
    topic.recorded.info.messages = static_cast<int>(topic.messages.size());
    topics.push_back(std::move(topic));
  }
  gw::sensors::TopicChoice asked;
  const std::uint8_t ask = in.byte();
  if (!topics.empty()) {
    const std::string& named = topics[ask % topics.size()].recorded.info.topic;
    switch ((ask >> 4) % 5) {
      case 1: asked.rgb = named; break;
      case 2: asked.depth = named; break;
      case 3: asked.cloud = named; break;
      case 4: asked.info = "/not/there"; break;
      default: break;
    }
  }
  auto recording = std::make_shared<MemoryRecording>(std::move(topics));
  (void)gw::recordings::chooseTopics(*recording, asked);
  auto source = gw::recordings::RecordingSource::create(recording, asked);
  if (!source) return 0;
  (void)(*source)->describe();
  (void)(*source)->frameRateHz();
  for (int i = 0; i < (*source)->frameCount() && i < 3; ++i) {
    (void)(*source)->frameTimeS(i);
    (void)(*source)->frame(i);
  }
  return 0;
}
