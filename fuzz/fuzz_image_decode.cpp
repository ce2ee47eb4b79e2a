// Image and depth decoding: the one decoder (decodeImageBytes: PNG, JPEG, ... under the project's
// size limits) in each mode the readers use, the raw-depth-to-metres conversion, and the RGB-D
// input's file loaders (loadColorImage, loadDepthImage: 16-bit PNG depth) on the bytes as a file
// in /dev/shm. The first byte picks the depth scale.
#include "fuzz_support.h"
#include "sensors/image_decode.h"
#include "sensors/rgbd_input.h"

#include <opencv2/imgcodecs.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = gw::fuzz::scratchPath("image.png");
  gw::fuzz::Bytes in(data, size);
  const double scales[] = {1000.0, 5000.0, 1.0, 0.0, -1.0, 1e-300, 1e300, 65535.0};
  const double scale = scales[in.byte() % 8];
  const std::string bytes = in.rest();
  for (int flags : {cv::IMREAD_UNCHANGED, cv::IMREAD_COLOR, cv::IMREAD_GRAYSCALE, cv::IMREAD_ANYDEPTH}) {
    auto image = gw::sensors::decodeImageBytes(bytes, flags, "fuzz");
    if (image && image->channels() == 1) (void)gw::sensors::depthToMetres(*image, scale, "fuzz");
  }
  gw::fuzz::writeText(path, bytes);
  (void)gw::sensors::loadColorImage(path);
  (void)gw::sensors::loadDepthImage(path, scale);
  return 0;
}
