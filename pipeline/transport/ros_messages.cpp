#include "transport/ros_messages.h"

#include "core/text.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/encoding.h"
#include "projection/distortion.h"
#include "projection/projection.h"
#include "sensors/cloud_blob.h"
#include "sensors/image_decode.h"
#include "sensors/intrinsics_io.h"
#include "sensors/pcd_input.h"

#include <opencv2/imgcodecs.hpp>

namespace gw::transport {
namespace {

using nlohmann::json;

struct Encoding {
  const char* name;
  int rawType;  // as laid out in the message
  int bytesPerChannel;
};

constexpr Encoding kEncodings[] = {
    {"rgb8", CV_8UC3, 1},  {"bgr8", CV_8UC3, 1},   {"rgba8", CV_8UC4, 1},   {"bgra8", CV_8UC4, 1},
    {"mono8", CV_8UC1, 1}, {"16UC1", CV_16UC1, 2}, {"mono16", CV_16UC1, 2}, {"32FC1", CV_32FC1, 4},
};

const Encoding* findEncoding(const std::string& name) {
  for (const auto& e : kEncodings)
    if (name == e.name) return &e;
  return nullptr;
}

std::string encodingList() {
  std::string s;
  for (const auto& e : kEncodings) s += (s.empty() ? "" : ", ") + std::string(e.name);
  return s;
}

Result<std::uint64_t> uintField(const json& msg, const char* key, const std::string& topic,
                                std::uint64_t max) {
  if (!msg.contains(key) || !msg[key].is_number_integer() || msg[key].get<std::int64_t>() < 0)
    return makeError(topic + ": \"" + key + "\" is missing or not a non-negative integer");
  const auto v = msg[key].get<std::uint64_t>();
  if (v > max)
    return makeError(topic + ": \"" + key + "\" is " + std::to_string(v) + ", more than " +
                     std::to_string(max));
  return v;
}

bool flagField(const json& msg, const char* key) {
  if (!msg.contains(key)) return false;
  const json& v = msg[key];
  return v.is_boolean() ? v.get<bool>() : (v.is_number() && v.get<double>() != 0);
}

// Multi-byte samples of a big-endian message, swapped in place to this machine's order.
void swapSamples(std::uint8_t* data, std::size_t count, int bytes) {
  for (std::size_t i = 0; i < count; ++i, data += bytes) std::reverse(data, data + bytes);
}

int datatypeBytes(int datatype) {
  switch (datatype) {
    case 1:
    case 2:
      return 1;
    case 3:
    case 4:
      return 2;
    case 5:
    case 6:
    case 7:
      return 4;
    case 8:
      return 8;
    default:
      return 0;
  }
}

// Colour in the message's channel order -> BGR, without QtGui or OpenCV's imgproc.
cv::Mat toBgr(const cv::Mat& raw, const std::string& encoding) {
  if (encoding == "bgr8" || raw.channels() == 1) return raw;
  cv::Mat bgr(raw.size(), CV_8UC3);
  const bool rgbOrder = encoding == "rgb8" || encoding == "rgba8";
  const int fromTo[] = {0, rgbOrder ? 2 : 0, 1, 1, 2, rgbOrder ? 0 : 2};
  cv::mixChannels(&raw, 1, &bgr, 1, fromTo, 3);
  return bgr;
}

Status checkImageData(const std::string& topic, std::uint64_t width, std::uint64_t height,
                      std::uint64_t step, std::uint64_t pixelBytes, const std::string& encoding,
                      std::uint64_t dataBytes) {
  if (step < width * pixelBytes)
    return makeError(topic + ": step " + std::to_string(step) + " is less than width " +
                     std::to_string(width) + " x " + std::to_string(pixelBytes) +
                     " bytes per pixel of " + encoding);
  if (dataBytes != step * height)
    return makeError(topic + ": data has " + std::to_string(dataBytes) + " bytes, but step " +
                     std::to_string(step) + " x height " + std::to_string(height) + " is " +
                     std::to_string(step * height) +
                     (dataBytes < step * height ? " (truncated)" : " (longer than the image)"));
  return {};
}

}  // namespace

RosHeader decodeHeader(const json& msg) {
  RosHeader h;
  if (!msg.is_object() || !msg.contains("header") || !msg["header"].is_object()) return h;
  const json& header = msg["header"];
  if (header.contains("frame_id") && header["frame_id"].is_string())
    h.frameId = header["frame_id"].get<std::string>();
  if (!header.contains("stamp") || !header["stamp"].is_object()) return h;
  const json& stamp = header["stamp"];
  auto number = [&](const char* a, const char* b) {
    for (const char* k : {a, b})
      if (stamp.contains(k) && stamp[k].is_number()) return stamp[k].get<double>();
    return 0.0;
  };
  h.stampS = number("sec", "secs") + 1e-9 * number("nanosec", "nsecs");
  return h;
}

Result<std::string> decodeByteField(const json& msg, const char* key, const std::string& topic,
                                    std::uint64_t maxBytes) {
  if (!msg.is_object() || !msg.contains(key))
    return makeError(topic + ": the message has no \"" + key + "\"");
  const json& field = msg[key];
  if (field.is_string()) {
    const auto& text = field.get_ref<const std::string&>();
    if (text.size() / 4 * 3 > maxBytes + 3)
      return makeError(topic + ": \"" + key + "\" holds more than " + std::to_string(maxBytes) +
                       " bytes");
    auto decoded = base64Decode(text);
    if (!decoded) return makeError(topic + ": \"" + key + "\" is not valid base64 text");
    return std::move(*decoded);
  }
  if (field.is_binary()) {  // a CBOR byte string (rosbridge's CBOR compression)
    const auto& bytes = field.get_binary();
    if (bytes.size() > maxBytes)
      return makeError(topic + ": \"" + key + "\" holds more than " + std::to_string(maxBytes) +
                       " bytes");
    return std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  }
  if (!field.is_array())
    return makeError(topic + ": \"" + key + "\" is neither base64 text, bytes nor an array of bytes");
  if (field.size() > maxBytes)
    return makeError(topic + ": \"" + key + "\" holds more than " + std::to_string(maxBytes) +
                     " bytes");
  std::string bytes(field.size(), '\0');
  for (std::size_t i = 0; i < field.size(); ++i) {
    const json& b = field[i];
    if (!b.is_number_integer() || b.get<std::int64_t>() < 0 || b.get<std::int64_t>() > 255)
      return makeError(topic + ": \"" + key + "\"[" + std::to_string(i) +
                       "] is not a byte (0..255)");
    bytes[i] = static_cast<char>(b.get<int>());
  }
  return bytes;
}

Result<RosImage> decodeImage(const json& msg, const std::string& topic) {
  if (!msg.is_object()) return makeError(topic + ": an Image message must be a JSON object");
  auto width = uintField(msg, "width", topic, kMaxRosImageSide);
  if (!width) return Error{width.error()};
  auto height = uintField(msg, "height", topic, kMaxRosImageSide);
  if (!height) return Error{height.error()};
  if (*width == 0 || *height == 0) return makeError(topic + ": the image is empty (0 pixels)");
  const std::string encoding = msg.contains("encoding") && msg["encoding"].is_string()
                                   ? msg["encoding"].get<std::string>()
                                   : std::string();
  const Encoding* enc = findEncoding(encoding);
  if (!enc)
    return makeError(topic + ": unknown image encoding '" + truncateUtf8(encoding, 40) +
                     "' (accepted: " + encodingList() + ")");
  auto step = uintField(msg, "step", topic, kMaxRosDataBytes);
  if (!step) return Error{step.error()};
  const std::uint64_t pixelBytes = CV_ELEM_SIZE(enc->rawType);
  if (*step * *height > kMaxRosDataBytes)
    return makeError(topic + ": step x height is more than this reader accepts");
  if (auto st =
          checkImageData(topic, *width, *height, *step, pixelBytes, encoding, *step * *height);
      !st)
    return Error{st.error()};
  auto data = decodeByteField(msg, "data", topic, *step * (*height + 1));
  if (!data) return Error{data.error()};
  return imageFromFields({*width, *height, *step, encoding, flagField(msg, "is_bigendian")},
                         *data, decodeHeader(msg), topic);
}

Result<RosImage> imageFromFields(const ImageFields& f, const std::string& data, RosHeader header,
                                 const std::string& topic) {
  const Encoding* enc = findEncoding(f.encoding);
  if (!enc)
    return makeError(topic + ": unknown image encoding '" + truncateUtf8(f.encoding, 40) +
                     "' (accepted: " + encodingList() + ")");
  if (f.width == 0 || f.height == 0) return makeError(topic + ": the image is empty (0 pixels)");
  if (f.width > kMaxRosImageSide || f.height > kMaxRosImageSide)
    return makeError(topic + ": the image is " + std::to_string(f.width) + "x" +
                     std::to_string(f.height) + ", larger than this reader accepts");
  if (auto st = checkImageData(topic, f.width, f.height, f.step, CV_ELEM_SIZE(enc->rawType),
                               f.encoding, data.size());
      !st)
    return Error{st.error()};
  // Rows start on a whole sample (OpenCV refuses, by throwing, a step that is not a multiple of it).
  if (const std::uint64_t sample = CV_ELEM_SIZE1(enc->rawType); f.step % sample != 0)
    return makeError(topic + ": step " + std::to_string(f.step) + " is not a multiple of the " +
                     std::to_string(sample) + " bytes of one " + f.encoding + " sample");
  cv::Mat view(int(f.height), int(f.width), enc->rawType, const_cast<char*>(data.data()),
               std::size_t(f.step));
  cv::Mat raw = view.clone();
  if (enc->bytesPerChannel > 1 && f.bigEndian)
    swapSamples(raw.data, raw.total(), enc->bytesPerChannel);
  RosImage out;
  out.header = std::move(header);
  out.encoding = f.encoding;
  out.image = toBgr(raw, f.encoding);
  return out;
}

Result<RosImage> compressedImageFromFields(const std::string& format, const std::string& data,
                                           RosHeader header, const std::string& topic) {
  // image_transport writes "jpeg", "png", or "<encoding>; <codec> compressed <encoding>";
  // compressedDepth's extra header is not supported.
  std::string codec = format;
  if (const auto semi = format.find(';'); semi != std::string::npos) {
    codec = format.substr(semi + 1);
    if (codec.find("compressedDepth") != std::string::npos)
      return makeError(topic + ": CompressedImage format '" + truncateUtf8(format, 60) +
                       "' (compressedDepth) is not supported; accepted: jpeg, png");
  }
  codec = lower(codec);
  const bool png = codec.find("png") != std::string::npos;
  const bool jpeg = codec.find("jpeg") != std::string::npos || codec.find("jpg") != std::string::npos;
  if (!png && !jpeg)
    return makeError(topic + ": unknown CompressedImage format '" + truncateUtf8(format, 60) +
                     "' (accepted: jpeg, png)");
  auto image = sensors::decodeImageBytes(data, cv::IMREAD_UNCHANGED, topic);
  if (!image) return Error{image.error()};
  RosImage out;
  out.header = std::move(header);
  if (image->type() == CV_8UC4) {
    cv::Mat bgr(image->size(), CV_8UC3);
    const int fromTo[] = {0, 0, 1, 1, 2, 2};
    cv::mixChannels(&*image, 1, &bgr, 1, fromTo, 3);
    *image = bgr;
  }
  switch (image->type()) {
    case CV_8UC3: out.encoding = "bgr8"; break;
    case CV_8UC1: out.encoding = "mono8"; break;
    case CV_16UC1: out.encoding = "16UC1"; break;
    default:
      return makeError(topic + ": the " + (png ? "PNG" : "JPEG") +
                       " decodes to an image of a type this reader does not take");
  }
  out.image = std::move(*image);
  return out;
}

Result<RosCameraInfo> decodeCameraInfo(const json& msg, const std::string& topic) {
  if (!msg.is_object()) return makeError(topic + ": a CameraInfo message must be a JSON object");
  CameraInfoFields f;
  const char* kKey = msg.contains("k") ? "k" : "K";
  if (!msg.contains(kKey) || !msg[kKey].is_array() || msg[kKey].size() != 9)
    return makeError(topic + ": CameraInfo has no 3x3 K (9 numbers)");
  for (int i = 0; i < 9; ++i) {
    if (!msg[kKey][size_t(i)].is_number()) return makeError(topic + ": K holds a non-number");
    f.k[i] = msg[kKey][size_t(i)].get<double>();
  }
  auto width = uintField(msg, "width", topic, kMaxRosImageSide);
  if (!width) return Error{width.error()};
  auto height = uintField(msg, "height", topic, kMaxRosImageSide);
  if (!height) return Error{height.error()};
  f.width = *width, f.height = *height;
  const char* dKey = msg.contains("d") ? "d" : "D";
  if (msg.contains(dKey) && msg[dKey].is_array())
    for (const auto& x : msg[dKey]) {
      if (!x.is_number()) return makeError(topic + ": CameraInfo's D holds a non-number");
      f.d.push_back(x.get<double>());
    }
  const auto model = msg.find("distortion_model");
  if (model != msg.end() && model->is_string()) f.distortionModel = model->get<std::string>();
  return cameraInfoFromFields(f, decodeHeader(msg), topic);
}

Result<RosCameraInfo> cameraInfoFromFields(const CameraInfoFields& f, RosHeader header,
                                           const std::string& topic) {
  if (f.width > kMaxRosImageSide || f.height > kMaxRosImageSide ||
      f.width * f.height > kMaxRosFramePixels)
    return makeError(topic + ": CameraInfo declares a " + std::to_string(f.width) + "x" +
                     std::to_string(f.height) + " image, more than the " +
                     std::to_string(kMaxRosFramePixels >> 20) + " MP accepted");
  const double* k = f.k;
  RosCameraInfo info;
  info.header = std::move(header);
  info.K = Intrinsics{k[0], k[4], k[2], k[5], int(f.width), int(f.height)};
  if (!info.K.valid() || !std::isfinite(info.K.fx) || !std::isfinite(info.K.fy) ||
      !std::isfinite(info.K.cx) || !std::isfinite(info.K.cy) || std::abs(k[8] - 1) > 1e-9 ||
      k[1] != 0 || k[3] != 0 || k[6] != 0 || k[7] != 0)
    return makeError(topic +
                     ": K is not a pinhole matrix [fx 0 cx; 0 fy cy; 0 0 1] with fx, fy > 0 "
                     "and a non-zero image size");
  if (auto st = projection::setDistortion(info.K, f.distortionModel, f.d, topic + ": CameraInfo"); !st)
    return Error{st.error()};
  return info;
}

namespace {

Result<std::vector<pcl::PCLPointField>> decodeFields(const json& msg, std::uint64_t pointStep,
                                                     const std::string& topic) {
  if (!msg.contains("fields") || !msg["fields"].is_array() || msg["fields"].empty() ||
      msg["fields"].size() > 64)
    return makeError(topic + ": PointCloud2 has no list of fields");
  std::vector<pcl::PCLPointField> fields;
  for (const auto& f : msg["fields"]) {
    if (!f.is_object() || !f.contains("name") || !f["name"].is_string())
      return makeError(topic + ": a PointCloud2 field has no name");
    pcl::PCLPointField field;
    field.name = f["name"].get<std::string>();
    auto offset = uintField(f, "offset", topic + " field " + field.name, pointStep);
    if (!offset) return Error{offset.error()};
    auto datatype = uintField(f, "datatype", topic + " field " + field.name, 8);
    if (!datatype || datatypeBytes(int(*datatype)) == 0)
      return makeError(topic + ": field '" + field.name + "' has an unknown datatype");
    auto count =
        f.contains("count") ? uintField(f, "count", topic, 1 << 16) : Result<std::uint64_t>(1);
    if (!count) return Error{count.error()};
    field.offset = std::uint32_t(*offset);
    field.datatype = std::uint8_t(*datatype);
    field.count = std::uint32_t(std::max<std::uint64_t>(1, *count));
    if (field.offset + std::uint64_t(datatypeBytes(field.datatype)) * field.count > pointStep)
      return makeError(topic + ": field '" + field.name + "' at offset " +
                       std::to_string(field.offset) + " lies outside point_step " +
                       std::to_string(pointStep));
    fields.push_back(field);
  }
  return fields;
}

void swapCloud(pcl::PCLPointCloud2& cloud) {
  for (std::uint32_t r = 0; r < cloud.height; ++r)
    for (std::uint32_t c = 0; c < cloud.width; ++c) {
      std::uint8_t* point = cloud.data.data() + std::uint64_t(r) * cloud.row_step +
                            std::uint64_t(c) * cloud.point_step;
      for (const auto& f : cloud.fields)
        swapSamples(point + f.offset, f.count, datatypeBytes(f.datatype));
    }
  cloud.is_bigendian = false;
}

}  // namespace

Result<pcl::PCLPointCloud2> decodePointCloud2(const json& msg, const std::string& topic) {
  if (!msg.is_object()) return makeError(topic + ": a PointCloud2 message must be a JSON object");
  auto width = uintField(msg, "width", topic, 1u << 28);
  if (!width) return Error{width.error()};
  auto height = uintField(msg, "height", topic, 1u << 28);
  if (!height) return Error{height.error()};
  auto pointStep = uintField(msg, "point_step", topic, 1 << 16);
  if (!pointStep) return Error{pointStep.error()};
  auto rowStep = uintField(msg, "row_step", topic, kMaxRosDataBytes);
  if (!rowStep) return Error{rowStep.error()};
  if (*width * *height == 0) return makeError(topic + ": empty cloud (0 points)");
  if (*rowStep < *width * *pointStep)
    return makeError(topic + ": row_step " + std::to_string(*rowStep) + " is less than width " +
                     std::to_string(*width) + " x point_step " + std::to_string(*pointStep));
  if (*rowStep * *height > kMaxRosDataBytes)
    return makeError(topic + ": row_step x height is more than this reader accepts");
  auto fields = decodeFields(msg, *pointStep, topic);
  if (!fields) return Error{fields.error()};
  auto data = decodeByteField(msg, "data", topic, *rowStep * *height + 1);
  if (!data) return Error{data.error()};
  pcl::PCLPointCloud2 cloud;
  cloud.header.frame_id = decodeHeader(msg).frameId;
  cloud.width = std::uint32_t(*width), cloud.height = std::uint32_t(*height);
  cloud.point_step = std::uint32_t(*pointStep), cloud.row_step = std::uint32_t(*rowStep);
  cloud.fields = std::move(*fields);
  cloud.is_dense = flagField(msg, "is_dense");
  cloud.is_bigendian = flagField(msg, "is_bigendian");
  return checkedCloud(std::move(cloud), *data, topic);
}

Result<pcl::PCLPointCloud2> checkedCloud(pcl::PCLPointCloud2 cloud, const std::string& data,
                                         const std::string& topic) {
  const std::uint64_t width = cloud.width, height = cloud.height;
  const std::uint64_t pointStep = cloud.point_step, rowStep = cloud.row_step;
  if (width * height == 0) return makeError(topic + ": empty cloud (0 points)");
  // A point of no bytes would let width x height pass every size check below and be looped over.
  if (pointStep == 0) return makeError(topic + ": point_step is 0 (corrupt)");
  if (rowStep < width * pointStep)
    return makeError(topic + ": row_step " + std::to_string(rowStep) + " is less than width " +
                     std::to_string(width) + " x point_step " + std::to_string(pointStep));
  if (rowStep * height > kMaxRosDataBytes)
    return makeError(topic + ": row_step x height is more than this reader accepts");
  for (const auto& f : cloud.fields) {
    if (datatypeBytes(f.datatype) == 0)
      return makeError(topic + ": field '" + f.name + "' has an unknown datatype");
    if (f.offset + std::uint64_t(datatypeBytes(f.datatype)) * std::max<std::uint32_t>(1, f.count) >
        pointStep)
      return makeError(topic + ": field '" + f.name + "' at offset " + std::to_string(f.offset) +
                       " lies outside point_step " + std::to_string(pointStep));
  }
  if (data.size() != rowStep * height)
    return makeError(topic + ": data has " + std::to_string(data.size()) + " bytes, but row_step " +
                     std::to_string(rowStep) + " x height " + std::to_string(height) + " is " +
                     std::to_string(rowStep * height) +
                     (data.size() < rowStep * height ? " (truncated)" : " (too long)"));
  cloud.data.assign(data.begin(), data.end());
  if (cloud.is_bigendian) swapCloud(cloud);
  return cloud;
}

Result<cv::Mat> colourOf(const RosImage& image, const std::string& topic) {
  if (image.image.type() == CV_8UC3) return image.image;
  if (image.image.type() == CV_8UC1) {
    cv::Mat bgr;
    cv::merge(std::vector<cv::Mat>{image.image, image.image, image.image}, bgr);
    return bgr;
  }
  return makeError(topic + ": encoding " + image.encoding + " is depth, not a colour image");
}

Result<cv::Mat> depthOf(const RosImage& image, double depthScale16U, const std::string& topic) {
  if (image.image.type() != CV_16UC1 && image.image.type() != CV_32FC1)
    return makeError(topic + ": encoding " + image.encoding +
                     " is not depth (16UC1 millimetres or 32FC1 metres)");
  return sensors::depthToMetres(image.image, depthScale16U, topic);
}

Result<Frame> rgbdFrame(const RosImage& colour, const RosImage& depth, Intrinsics K,
                        double depthScale16U, const std::string& what) {
  auto bgr = colourOf(colour, what);
  if (!bgr) return Error{bgr.error()};
  auto metres = depthOf(depth, depthScale16U, what);
  if (!metres) return Error{metres.error()};
  if (bgr->size() != metres->size())
    return makeError(what + ": depth is " + std::to_string(metres->cols) + "x" +
                     std::to_string(metres->rows) + " but colour is " + std::to_string(bgr->cols) +
                     "x" + std::to_string(bgr->rows) + ": sizes must match");
  if (auto st = sensors::fitIntrinsicsToImage(K, bgr->cols, bgr->rows, what); !st) return Error{st.error()};
  if (!K.valid()) return makeError(what + ": no valid camera info for this colour/depth pair");
  Frame frame;
  frame.bgr = *bgr;
  projection::undistortImages(frame.bgr, &*metres, K);
  frame.xyz = projection::backProjectDepth(*metres, K);
  frame.K = K;
  frame.timestampS = colour.header.stampS;
  frame.source = what;
  return frame;
}

namespace {

bool hasField(const pcl::PCLPointCloud2& cloud, const char* name) {
  return std::any_of(cloud.fields.begin(), cloud.fields.end(),
                     [name](const auto& f) { return f.name == name; });
}

}  // namespace

Result<Frame> cloudFrame(const pcl::PCLPointCloud2& cloud, const Intrinsics* K,
                         const std::string& topic) {
  const bool colour = hasField(cloud, "rgb") || hasField(cloud, "rgba");
  auto columns = sensors::extractCloud(cloud, colour, topic);
  if (!columns) return Error{columns.error()};
  if (columns->height > 1) return sensors::organizedCloudFrame(*columns, colour, topic);
  if (!K || !K->valid())
    return makeError(topic +
                     ": an unorganized cloud (height 1) needs camera info to be "
                     "projected into an image, and none has arrived");
  if (std::uint64_t(K->width) * std::uint64_t(K->height) > kMaxRosFramePixels)
    return makeError(topic + ": the camera info declares a " + std::to_string(K->width) + "x" +
                     std::to_string(K->height) + " image, more than the " +
                     std::to_string(kMaxRosFramePixels >> 20) + " MP a cloud is projected into");
  Frame frame;
  frame.K = *K;
  frame.bgr = cv::Mat(K->height, K->width, CV_8UC3, cv::Scalar::all(0));
  if (projection::registerCameraPoints(frame, columns->xyz) == 0)
    return makeError(topic + ": no point of the cloud lands in the " + std::to_string(K->width) +
                     "x" + std::to_string(K->height) +
                     " image (is the cloud in the camera's optical frame?)");
  for (int v = 0; v < frame.lidarIndex.rows; ++v)
    for (int u = 0; u < frame.lidarIndex.cols; ++u) {
      const int i = frame.lidarIndex.at<int>(v, u);
      if (i >= 0)
        frame.bgr.at<cv::Vec3b>(v, u) = colour ? columns->bgr[size_t(i)] : cv::Vec3b(255, 255, 255);
    }
  frame.source = topic;
  return frame;
}

json encodeHeader(double stampS, const std::string& frameId) {
  const double sec = std::floor(stampS);
  return {
      {"stamp",
       {{"sec", std::int64_t(sec)}, {"nanosec", std::int64_t(std::llround((stampS - sec) * 1e9))}}},
      {"frame_id", frameId}};
}

namespace {

std::string base64(const void* data, std::size_t size) {
  return base64Encode(std::string_view(static_cast<const char*>(data), size));
}

}  // namespace

Result<json> encodeImage(const cv::Mat& image, const std::string& encoding, double stampS,
                         const std::string& frameId) {
  const Encoding* enc = findEncoding(encoding);
  if (!enc) return makeError("cannot encode an image as unknown encoding '" + encoding + "'");
  const int expected = CV_MAT_CN(enc->rawType) >= 3 ? CV_8UC3 : enc->rawType;
  if (image.type() != expected || image.empty())
    return makeError("an image for encoding " + encoding + " must be " +
                     (expected == CV_8UC3 ? "CV_8UC3 BGR" : "one channel of its sample type"));
  cv::Mat raw(image.size(), enc->rawType, cv::Scalar::all(255));
  if (CV_MAT_CN(enc->rawType) >= 3) {
    const bool rgbOrder = encoding == "rgb8" || encoding == "rgba8";
    const int fromTo[] = {0, rgbOrder ? 2 : 0, 1, 1, 2, rgbOrder ? 0 : 2};
    cv::mixChannels(&image, 1, &raw, 1, fromTo, 3);
  } else {
    image.copyTo(raw);
  }
  const std::size_t step = std::size_t(raw.cols) * raw.elemSize();
  return json{{"header", encodeHeader(stampS, frameId)},
              {"height", raw.rows},
              {"width", raw.cols},
              {"encoding", encoding},
              {"is_bigendian", 0},
              {"step", step},
              {"data", base64(raw.data, step * std::size_t(raw.rows))}};
}

json encodeCameraInfo(const Intrinsics& K, double stampS, const std::string& frameId) {
  return {{"header", encodeHeader(stampS, frameId)},
          {"height", K.height},
          {"width", K.width},
          {"distortion_model", "plumb_bob"},
          {"d", {0.0, 0.0, 0.0, 0.0, 0.0}},
          {"k", {K.fx, 0.0, K.cx, 0.0, K.fy, K.cy, 0.0, 0.0, 1.0}},
          {"r", {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0}},
          {"p", {K.fx, 0.0, K.cx, 0.0, 0.0, K.fy, K.cy, 0.0, 0.0, 0.0, 1.0, 0.0}}};
}

json encodePointCloud2(const pcl::PCLPointCloud2& cloud, double stampS,
                       const std::string& frameId) {
  json fields = json::array();
  for (const auto& f : cloud.fields)
    fields.push_back({{"name", f.name},
                      {"offset", f.offset},
                      {"datatype", int(f.datatype)},
                      {"count", f.count}});
  return {{"header", encodeHeader(stampS, frameId)},
          {"height", cloud.height},
          {"width", cloud.width},
          {"fields", fields},
          {"is_bigendian", bool(cloud.is_bigendian)},
          {"point_step", cloud.point_step},
          {"row_step", cloud.row_step},
          {"data", base64(cloud.data.data(), cloud.data.size())},
          {"is_dense", bool(cloud.is_dense)}};
}

}  // namespace gw::transport
