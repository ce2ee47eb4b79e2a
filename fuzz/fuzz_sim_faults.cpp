// Simulator fault files (execute --faults FILE): the bounded JSON parse and
// robot::simFaultsFromJson as execute's readFaults calls them (step ids as strings or whole
// numbers, stall_timeout a positive number, unknown keys refused).
#include "core/json_limits.h"
#include "fuzz_support.h"
#include "robot/sim_arm.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto j = gw::parseJsonBounded(text, "faults.json");
  if (!j) return 0;
  auto faults = gw::robot::simFaultsFromJson(*j);
  if (faults && !(faults->stallTimeout == faults->stallTimeout)) __builtin_trap();
  return 0;
}
