// The scene file as the commands read it from disk: plan::loadScene (the scene.json, and its cloud
// and the objects' points files beside it) and robot::readBoundScene (the approve / execute path:
// the bytes hashed are the bytes parsed, the cloud hashed before and after it is read). The
// bytes are the scene.json in a folder of /dev/shm that holds small real input files
// (fuzz/seeds/scene_files), so the seeds' relative paths resolve.
#include "fuzz_support.h"
#include "plan/scene.h"
#include "robot/approval_unit.h"

#include <filesystem>

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  gw::fuzz::quietPcl();
  std::filesystem::copy(std::string(GW_FUZZ_SEEDS) + "/scene_files", gw::fuzz::scratchDir(),
                        std::filesystem::copy_options::overwrite_existing | std::filesystem::copy_options::recursive);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = gw::fuzz::scratchPath("perceived_scene.json");
  gw::fuzz::writeFile(path, data, size);
  // With its cloud and object points when the first byte is odd (PCL's reads are the slow part;
  // readBoundScene reads the cloud every time).
  (void)gw::plan::loadScene(path, size > 0 && (data[0] & 1));
  (void)gw::robot::readBoundScene(path);
  return 0;
}
