// sensor_msgs as rosbridge writes them in JSON (Image, CameraInfo, PointCloud2, `data` as base64
// text or a byte array) decoded into the pipeline's images and Frames, and encoded back.
// Every size in a message is checked against its data; errors name the topic and the problem.
#pragma once

#include <pcl/PCLPointCloud2.h>

#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/frame.h"
#include "core/result.h"

namespace gw::transport {

constexpr int kMaxRosImageSide = 20000;
// A frame a cloud is projected into (CameraInfo's width x height): 64 MP at most, so a tiny
// CameraInfo declaring 20000 x 20000 never makes gigabytes of image buffers.
constexpr std::uint64_t kMaxRosFramePixels = 64ull << 20;
constexpr std::uint64_t kMaxRosDataBytes = 512ull << 20;
// REP 118: 16UC1 depth is millimetres.
constexpr double kRosDepthScale16U = 1000;

struct RosHeader {
  double stampS = 0;  // stamp.sec(s) + stamp.nanosec / nsecs, 0 when absent
  std::string frameId;
};

struct RosImage {
  RosHeader header;
  std::string encoding;
  // rgb8 / bgr8 / rgba8 / bgra8 -> CV_8UC3 BGR; mono8 -> CV_8UC1; 16UC1 -> CV_16UC1 raw;
  // 32FC1 -> CV_32FC1 metres. Always little-endian and continuous.
  cv::Mat image;
};

struct RosCameraInfo {
  RosHeader header;
  Intrinsics K;  // width and height from the message; D and its model as given (undone on frames)
};

RosHeader decodeHeader(const nlohmann::json& msg);
// The bytes of a uint8[] field: base64 text (what rosbridge sends as JSON), CBOR bytes (what it
// sends with CBOR compression) or an array of 0..255.
Result<std::string> decodeByteField(const nlohmann::json& msg, const char* key,
                                    const std::string& topic,
                                    std::uint64_t maxBytes = kMaxRosDataBytes);

Result<RosImage> decodeImage(const nlohmann::json& msg, const std::string& topic);

// The same messages however they travelled (JSON, ROS 1 serialization, CDR): the decoded fields
// and the raw `data` bytes, checked as above.
struct ImageFields {
  std::uint64_t width = 0, height = 0, step = 0;
  std::string encoding;
  bool bigEndian = false;
};
Result<RosImage> imageFromFields(const ImageFields& fields, const std::string& data,
                                 RosHeader header, const std::string& topic);
// sensor_msgs/CompressedImage: `format` "jpeg" or "png" (or image_transport's "<enc>; png
// compressed ..."); colour decodes to bgr8, grey to mono8, a 16-bit PNG to 16UC1.
Result<RosImage> compressedImageFromFields(const std::string& format, const std::string& data,
                                           RosHeader header, const std::string& topic);
struct CameraInfoFields {
  std::uint64_t width = 0, height = 0;
  double k[9] = {};
  std::string distortionModel;
  std::vector<double> d;
};
Result<RosCameraInfo> cameraInfoFromFields(const CameraInfoFields& fields, RosHeader header,
                                           const std::string& topic);
// `cloud` with its header fields set (no data yet): checks fields, steps and the size of
// `data`, then takes the data (big-endian swapped).
Result<pcl::PCLPointCloud2> checkedCloud(pcl::PCLPointCloud2 cloud, const std::string& data,
                                         const std::string& topic);
Result<RosCameraInfo> decodeCameraInfo(const nlohmann::json& msg, const std::string& topic);
// The PointCloud2 as PCL's blob (fields, steps and data checked; big-endian data swapped).
Result<pcl::PCLPointCloud2> decodePointCloud2(const nlohmann::json& msg, const std::string& topic);

// CV_8UC3 BGR from a colour or mono8 image.
Result<cv::Mat> colourOf(const RosImage& image, const std::string& topic);
// CV_32FC1 metres, NaN where there is no reading: 16UC1 is raw / depthScale16U (0 = none),
// 32FC1 is metres already (NaN, zero, negative or infinite = none).
Result<cv::Mat> depthOf(const RosImage& image, double depthScale16U, const std::string& topic);

// Colour and depth registered as the sensors stage does for RGB-D files (the same
// back-projection): sizes must match; K's width and height come from the images.
Result<Frame> rgbdFrame(const RosImage& colour, const RosImage& depth, Intrinsics K,
                        double depthScale16U, const std::string& what);
// An organized cloud (height > 1) becomes a frame as an organized PCD does (K recovered from the
// points). An unorganized one (height 1) is projected into the image that `K` describes (it must
// be valid, with its size): the frame then holds the points as a sparse scan, as LiDAR frames do.
// Clouds are taken to be in the camera's optical frame.
Result<Frame> cloudFrame(const pcl::PCLPointCloud2& cloud, const Intrinsics* K,
                         const std::string& topic);

nlohmann::json encodeHeader(double stampS, const std::string& frameId);
// `image` in the decoded form above (CV_8UC3 BGR for the colour encodings), written in
// `encoding`'s layout with base64 data.
Result<nlohmann::json> encodeImage(const cv::Mat& image, const std::string& encoding, double stampS,
                                   const std::string& frameId);
nlohmann::json encodeCameraInfo(const Intrinsics& K, double stampS, const std::string& frameId);
nlohmann::json encodePointCloud2(const pcl::PCLPointCloud2& cloud, double stampS,
                                 const std::string& frameId);

}  // namespace gw::transport
