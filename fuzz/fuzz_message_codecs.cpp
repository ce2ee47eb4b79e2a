// The recorded-message codecs on raw bytes: ROS 2 CDR (read here) and ROS 1 serialization (with
// the allocation bound), for Image, CompressedImage, CameraInfo, PointCloud2 and TFMessage. The
// first byte picks the encoding and the message type.
#include "recordings/message_codecs.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string encoding = data[0] & 1 ? "cdr" : "ros1";
  const std::string bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  switch ((data[0] >> 1) % 5) {
    case 0: (void)gw::recordings::decodeImageMessage(encoding, false, bytes, "fuzz"); break;
    case 1: (void)gw::recordings::decodeImageMessage(encoding, true, bytes, "fuzz"); break;
    case 2: (void)gw::recordings::decodeCameraInfoMessage(encoding, bytes, "fuzz"); break;
    case 3: (void)gw::recordings::decodeCloudMessage(encoding, bytes, "fuzz"); break;
    default: (void)gw::recordings::decodeTransformsMessage(encoding, bytes, "fuzz"); break;
  }
  return 0;
}
