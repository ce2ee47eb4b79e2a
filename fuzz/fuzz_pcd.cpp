// PCD files (ascii, binary, binary_compressed) through both readers: the organized-cloud frame
// loader and the LiDAR scan loader. PCL reads from a path, so the bytes go to a file in /dev/shm.
#include "fuzz_support.h"
#include "sensors/lidar_input.h"
#include "sensors/pcd_input.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  gw::fuzz::quietPcl();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = gw::fuzz::scratchPath("input.pcd");
  gw::fuzz::writeFile(path, data, size);
  (void)gw::sensors::loadOrganizedPcd(path);
  (void)gw::sensors::loadLidarScan(path);
  return 0;
}
