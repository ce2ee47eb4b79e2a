// KITTI calib.txt (P2, R0_rect, Tr_velo_to_cam) and the "fx,fy,cx,cy" intrinsics text.
#include "fuzz_support.h"
#include "sensors/intrinsics_io.h"
#include "sensors/lidar_input.h"

#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = gw::fuzz::scratchPath("calib.txt");
  gw::fuzz::writeFile(path, data, size);
  (void)gw::sensors::loadKittiCalib(path);
  if (size < 256) (void)gw::sensors::parseIntrinsics(std::string(reinterpret_cast<const char*>(data), size));
  return 0;
}
