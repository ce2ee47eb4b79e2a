// Sensor messages from ROS 1 serialization (roscpp_serialization with the sensor_msgs and
// tf2_msgs types) and from ROS 2 CDR (the reader below), into the rosbridge stage's decoded forms.
#include "recordings/message_codecs.h"
#include "core/encoding.h"

#include <ros/serialization.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <cstring>
#include <new>

namespace gw::recordings {
namespace {

// Sequences longer than this in one message are corrupt (the data of an image or a cloud is
// checked against its declared size afterwards).
constexpr std::uint32_t kMaxSequence = std::uint32_t(transport::kMaxRosDataBytes);

// ros::serialization resizes a vector to the length a message declares before it checks that the
// bytes are there, so a corrupt length (4 G elements of a uint8[]) would allocate gigabytes and
// only then find the message too short. The ROS 1 types are therefore decoded with an allocator
// that, while a message is decoded, refuses any one allocation larger than the message could
// fill: every element of a sequence takes at least one serialized byte, and no decoded element of
// these types is more than four times its serialized size (a PointField: 13 bytes serialized, 48
// in memory). The refusal is a bad_alloc, answered below as a corrupt length.
thread_local std::size_t tAllocationLimit = 0;  // 0: not decoding, no limit

template <class T>
struct BoundedAllocator {
  using value_type = T;
  template <class U>
  struct rebind {
    using other = BoundedAllocator<U>;
  };
  BoundedAllocator() noexcept = default;
  template <class U>
  BoundedAllocator(const BoundedAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    if (tAllocationLimit != 0 && n > tAllocationLimit / sizeof(T)) throw std::bad_alloc();
    return std::allocator<T>().allocate(n);
  }
  void deallocate(T* p, std::size_t n) noexcept { std::allocator<T>().deallocate(p, n); }
  template <class U>
  bool operator==(const BoundedAllocator<U>&) const noexcept { return true; }
  template <class U>
  bool operator!=(const BoundedAllocator<U>&) const noexcept { return false; }
};
using Bounded = BoundedAllocator<void>;

template <class Message>
Result<Message> fromRos1(const std::string& bytes, const char* type, const std::string& what) {
  Message msg;
  struct Limit {
    explicit Limit(std::size_t bytes) { tAllocationLimit = 8 * bytes + 4096; }
    ~Limit() { tAllocationLimit = 0; }
  } limit(bytes.size());
  try {
    ros::serialization::IStream stream(
        reinterpret_cast<std::uint8_t*>(const_cast<char*>(bytes.data())),
        std::uint32_t(bytes.size()));
    ros::serialization::deserialize(stream, msg);
  } catch (const std::bad_alloc&) {
    return makeError(what + ": not a valid ROS 1 " + type +
                     " (a sequence in it declares more elements than the message holds bytes)");
  } catch (const std::exception& e) {
    return makeError(what + ": not a valid ROS 1 " + type + " (" + e.what() + ")");
  }
  return msg;
}

template <class String>
std::string text(const String& s) {
  return std::string(s.data(), s.size());
}

transport::RosHeader headerOf(const std_msgs::Header_<Bounded>& h) {
  return {h.stamp.sec + 1e-9 * h.stamp.nsec, text(h.frame_id)};
}

template <class Bytes>
std::string bytesOf(const Bytes& data) {
  return std::string(data.begin(), data.end());
}

// ROS 2 CDR (XCDR1 plain): a 4-byte encapsulation header, then every primitive aligned to its
// size counted from the end of that header.
class CdrReader {
 public:
  CdrReader(const std::string& bytes, const std::string& what) : b_(bytes), what_(what) {}

  Status begin() {
    if (b_.size() < 4) return makeError(what_ + ": the CDR message is shorter than its header");
    if (b_[0] != 0 || (b_[1] != 0 && b_[1] != 1))
      return makeError(what_ + ": unknown CDR encapsulation 0x" + hex(b_[0]) + hex(b_[1]) +
                       " (plain CDR, little- or big-endian, is read)");
    bigEndian_ = b_[1] == 0;
    pos_ = 4;
    return {};
  }

  template <class T>
  T number() {
    T v{};
    align(sizeof(T));
    if (!take(sizeof(T))) return v;
    std::memcpy(&v, b_.data() + pos_ - sizeof(T), sizeof(T));
    if (bigEndian_ && sizeof(T) > 1) {
      auto* p = reinterpret_cast<unsigned char*>(&v);
      std::reverse(p, p + sizeof(T));
    }
    return v;
  }
  std::string string() {
    const auto n = number<std::uint32_t>();
    if (!take(n)) return {};
    const std::size_t len = n > 0 && b_[pos_ - 1] == '\0' ? n - 1 : n;
    return b_.substr(pos_ - n, len);
  }
  std::string bytes() {
    const auto n = number<std::uint32_t>();
    if (n > kMaxSequence || !take(n)) return {};
    return b_.substr(pos_ - n, n);
  }
  // A sequence's length, refused when its elements (of at least `elementBytes` each) could not
  // fit in what is left of the message.
  std::uint32_t count(std::size_t elementBytes = 1) {
    const auto n = number<std::uint32_t>();
    if (!failed_ && std::uint64_t(n) * elementBytes > b_.size() - pos_) fail();
    return failed_ ? 0 : n;
  }
  Status status(const char* type) const {
    if (!failed_) return {};
    return makeError(what_ + ": the CDR " + type + " is truncated or corrupt (at byte " +
                     std::to_string(pos_) + " of " + std::to_string(b_.size()) + ")");
  }

 private:
  static std::string hex(char c) {
    const char* digits = "0123456789abcdef";
    return {digits[(unsigned char)c >> 4], digits[c & 15]};
  }
  void align(std::size_t n) {
    const std::size_t rel = pos_ - 4;
    pos_ = 4 + (rel + n - 1) / n * n;
  }
  bool take(std::size_t n) {
    if (failed_ || pos_ > b_.size() || b_.size() - pos_ < n) return fail();
    pos_ += n;
    return true;
  }
  bool fail() {
    failed_ = true;
    pos_ = std::min(pos_, b_.size());
    return false;
  }

  const std::string& b_;
  const std::string& what_;
  std::size_t pos_ = 4;
  bool bigEndian_ = false;
  bool failed_ = false;
};

transport::RosHeader cdrHeader(CdrReader& r) {
  transport::RosHeader h;
  const auto sec = r.number<std::int32_t>();
  const auto nanosec = r.number<std::uint32_t>();
  h.stampS = sec + 1e-9 * nanosec;
  h.frameId = r.string();
  return h;
}

Status checkEncoding(const std::string& encoding, const std::string& what) {
  if (encoding == "ros1" || encoding == "cdr") return {};
  return makeError(what + ": unknown message encoding '" + truncateUtf8(encoding, 40) +
                   "' (accepted: cdr, ros1)");
}

Result<transport::RosImage> imageFromCdr(bool compressed, const std::string& bytes,
                                    const std::string& what) {
  CdrReader r(bytes, what);
  if (auto st = r.begin(); !st) return Error{st.error()};
  transport::RosHeader header = cdrHeader(r);
  if (compressed) {
    const std::string format = r.string();
    const std::string data = r.bytes();
    if (auto st = r.status("CompressedImage"); !st) return Error{st.error()};
    return transport::compressedImageFromFields(format, data, std::move(header), what);
  }
  transport::ImageFields f;
  f.height = r.number<std::uint32_t>();
  f.width = r.number<std::uint32_t>();
  f.encoding = r.string();
  f.bigEndian = r.number<std::uint8_t>() != 0;
  f.step = r.number<std::uint32_t>();
  const std::string data = r.bytes();
  if (auto st = r.status("Image"); !st) return Error{st.error()};
  return transport::imageFromFields(f, data, std::move(header), what);
}

}  // namespace

Result<transport::RosImage> decodeImageMessage(const std::string& encoding, bool compressed,
                                          const std::string& bytes, const std::string& what) {
  if (auto st = checkEncoding(encoding, what); !st) return Error{st.error()};
  if (encoding == "cdr") return imageFromCdr(compressed, bytes, what);
  if (compressed) {
    auto m = fromRos1<sensor_msgs::CompressedImage_<Bounded>>(bytes, "CompressedImage", what);
    if (!m) return Error{m.error()};
    return transport::compressedImageFromFields(text(m->format), bytesOf(m->data), headerOf(m->header), what);
  }
  auto m = fromRos1<sensor_msgs::Image_<Bounded>>(bytes, "Image", what);
  if (!m) return Error{m.error()};
  return transport::imageFromFields({m->width, m->height, m->step, text(m->encoding), m->is_bigendian != 0},
                               bytesOf(m->data), headerOf(m->header), what);
}

Result<transport::RosCameraInfo> decodeCameraInfoMessage(const std::string& encoding,
                                                    const std::string& bytes,
                                                    const std::string& what) {
  if (auto st = checkEncoding(encoding, what); !st) return Error{st.error()};
  transport::CameraInfoFields f;
  transport::RosHeader header;
  if (encoding == "cdr") {
    CdrReader r(bytes, what);
    if (auto st = r.begin(); !st) return Error{st.error()};
    header = cdrHeader(r);
    f.height = r.number<std::uint32_t>();
    f.width = r.number<std::uint32_t>();
    f.distortionModel = r.string();
    const std::uint32_t n = r.count(8);
    if (n > 64)  // no distortion model has more; reading only some would misplace K
      return makeError(what + ": the CameraInfo declares " + std::to_string(n) + " distortion coefficients");
    for (std::uint32_t i = 0; i < n; ++i) f.d.push_back(r.number<double>());
    for (double& k : f.k) k = r.number<double>();
    if (auto st = r.status("CameraInfo"); !st) return Error{st.error()};
  } else {
    auto m = fromRos1<sensor_msgs::CameraInfo_<Bounded>>(bytes, "CameraInfo", what);
    if (!m) return Error{m.error()};
    header = headerOf(m->header);
    f.height = m->height, f.width = m->width;
    f.distortionModel = text(m->distortion_model);
    if (m->D.size() > 64)
      return makeError(what + ": the CameraInfo declares " + std::to_string(m->D.size()) + " distortion coefficients");
    f.d.assign(m->D.begin(), m->D.end());
    std::copy(m->K.begin(), m->K.end(), f.k);
  }
  return transport::cameraInfoFromFields(f, std::move(header), what);
}

Result<pcl::PCLPointCloud2> decodeCloudMessage(const std::string& encoding,
                                               const std::string& bytes, const std::string& what) {
  if (auto st = checkEncoding(encoding, what); !st) return Error{st.error()};
  pcl::PCLPointCloud2 cloud;
  std::string data;
  transport::RosHeader header;
  if (encoding == "cdr") {
    CdrReader r(bytes, what);
    if (auto st = r.begin(); !st) return Error{st.error()};
    header = cdrHeader(r);
    cloud.height = r.number<std::uint32_t>();
    cloud.width = r.number<std::uint32_t>();
    const std::uint32_t n = r.count();
    if (n > 64) return makeError(what + ": PointCloud2 declares " + std::to_string(n) + " fields");
    for (std::uint32_t i = 0; i < n; ++i) {
      pcl::PCLPointField f;
      f.name = r.string();
      f.offset = r.number<std::uint32_t>();
      f.datatype = r.number<std::uint8_t>();
      f.count = r.number<std::uint32_t>();
      cloud.fields.push_back(f);
    }
    cloud.is_bigendian = r.number<std::uint8_t>() != 0;
    cloud.point_step = r.number<std::uint32_t>();
    cloud.row_step = r.number<std::uint32_t>();
    data = r.bytes();
    cloud.is_dense = r.number<std::uint8_t>() != 0;
    if (auto st = r.status("PointCloud2"); !st) return Error{st.error()};
  } else {
    auto m = fromRos1<sensor_msgs::PointCloud2_<Bounded>>(bytes, "PointCloud2", what);
    if (!m) return Error{m.error()};
    header = headerOf(m->header);
    cloud.height = m->height, cloud.width = m->width;
    for (const auto& mf : m->fields) {
      pcl::PCLPointField f;
      f.name = text(mf.name), f.offset = mf.offset, f.datatype = mf.datatype, f.count = mf.count;
      cloud.fields.push_back(f);
    }
    cloud.is_bigendian = m->is_bigendian, cloud.point_step = m->point_step;
    cloud.row_step = m->row_step, cloud.is_dense = m->is_dense;
    data = bytesOf(m->data);
  }
  cloud.header.frame_id = header.frameId;
  cloud.header.stamp = std::uint64_t(std::max(0.0, header.stampS) * 1e6);
  return transport::checkedCloud(std::move(cloud), data, what);
}

Result<std::vector<Transform>> decodeTransformsMessage(const std::string& encoding,
                                                       const std::string& bytes,
                                                       const std::string& what) {
  if (auto st = checkEncoding(encoding, what); !st) return Error{st.error()};
  std::vector<Transform> out;
  auto add = [&](transport::RosHeader h, std::string child, const double t[3], const double q[4]) {
    Transform tf;
    tf.parent = std::move(h.frameId), tf.child = std::move(child), tf.stampS = h.stampS;
    Eigen::Quaterniond rotation(q[3], q[0], q[1], q[2]);
    if (rotation.norm() < 1e-9) return false;
    tf.parentFromChild = Eigen::Translation3d(t[0], t[1], t[2]) * rotation.normalized();
    out.push_back(std::move(tf));
    return true;
  };
  if (encoding == "cdr") {
    CdrReader r(bytes, what);
    if (auto st = r.begin(); !st) return Error{st.error()};
    const std::uint32_t n = r.count();
    // A count past the message ends the read here (count() gives 0 then): an error, not "none".
    if (auto st = r.status("TFMessage"); !st) return Error{st.error()};
    for (std::uint32_t i = 0; i < n; ++i) {
      transport::RosHeader h = cdrHeader(r);
      std::string child = r.string();
      double t[3], q[4];
      for (double& v : t) v = r.number<double>();
      for (double& v : q) v = r.number<double>();
      if (auto st = r.status("TFMessage"); !st) return Error{st.error()};
      if (!add(std::move(h), std::move(child), t, q))
        return makeError(what + ": transform " + std::to_string(i) + " has a zero quaternion");
    }
    return out;
  }
  auto m = fromRos1<tf2_msgs::TFMessage_<Bounded>>(bytes, "TFMessage", what);
  if (!m) return Error{m.error()};
  for (const auto& ts : m->transforms) {
    const auto& tr = ts.transform;
    const double t[3] = {tr.translation.x, tr.translation.y, tr.translation.z};
    const double q[4] = {tr.rotation.x, tr.rotation.y, tr.rotation.z, tr.rotation.w};
    if (!add(headerOf(ts.header), text(ts.child_frame_id), t, q))
      return makeError(what + ": the transform to " + text(ts.child_frame_id) + " has a zero quaternion");
  }
  return out;
}

}  // namespace gw::recordings
