// PLY files (ascii and binary, any element layout) through the LiDAR scan loader; the bytes go
// to a file in /dev/shm because PCL reads from a path.
#include "fuzz_support.h"
#include "sensors/lidar_input.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  gw::fuzz::quietPcl();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = gw::fuzz::scratchPath("input.ply");
  gw::fuzz::writeFile(path, data, size);
  (void)gw::sensors::loadLidarScan(path);
  return 0;
}
