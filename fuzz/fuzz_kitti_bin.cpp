// KITTI velodyne .bin scans (N x 4 float32): any size, any float (NaN, inf, denormals).
#include "fuzz_support.h"
#include "sensors/lidar_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = gw::fuzz::scratchPath("input.bin");
  gw::fuzz::writeFile(path, data, size);
  const auto scan = gw::sensors::loadKittiBin(path);
  if (scan && scan->points.size() != size / 16) __builtin_trap();
  return 0;
}
