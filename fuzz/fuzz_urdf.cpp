// URDF files: robot::ArmModel::fromUrdf (urdfdom's parse, then the chain from the base link to
// the tool link with its joints' limits and velocities, which the arm option `urdf:FILE:BASE:TIP`
// loads), then the model's forward kinematics at home. The first byte picks the links of the
// chain. The reader takes a path: the bytes go to a file in /dev/shm.
#include "fuzz_support.h"
#include "robot/arm_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = gw::fuzz::scratchPath("arm.urdf");
  static const char* chains[][2] = {{"panda_link0", "panda_hand_tcp"}, {"panda_link0", "panda_link8"},
                                    {"base", "tool"}, {"panda_link0", "panda_link0"}};
  gw::fuzz::Bytes in(data, size);
  const auto& chain = chains[in.byte() % 4];
  gw::fuzz::writeText(path, in.rest());
  auto arm = gw::robot::ArmModel::fromUrdf(path, chain[0], chain[1]);
  if (!arm) return 0;
  (void)arm->forward(arm->home());
  (void)arm->linkFrames(arm->home());
  (void)arm->withinLimits(arm->home());
  return 0;
}
