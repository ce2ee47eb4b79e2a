// Scene JSON in both readers: the scene description (sensors: inputs, transforms, masks, objects,
// sequences with trajectories) and the perceived scene.json the verifier reads (plan). The bytes
// are written as scene.json into a folder in /dev/shm that also holds small real input files
// (fuzz/seeds/scene_files: cloud.pcd, calib.txt, velodyne.bin, intrinsics.json, trajectory.log,
// images), so relative paths in the seeds resolve and the readers go past the existence checks.
#include "fuzz_support.h"
#include "plan/scene.h"
#include "sensors/scene_description.h"

#include <nlohmann/json.hpp>

#include <filesystem>

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  gw::fuzz::quietPcl();
  // recursive: with overwrite_existing alone, copying a folder copies nothing (std::filesystem)
  std::filesystem::copy(std::string(GW_FUZZ_SEEDS) + "/scene_files", gw::fuzz::scratchDir(),
                        std::filesystem::copy_options::overwrite_existing | std::filesystem::copy_options::recursive);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = gw::fuzz::scratchPath("scene.json");
  gw::fuzz::writeFile(path, data, size);
  (void)gw::sensors::loadSceneDescription(path);
  const auto j = nlohmann::json::parse(data, data + size, nullptr, false);
  if (!j.is_discarded()) (void)gw::plan::sceneFromJson(j, path, true);
  return 0;
}
