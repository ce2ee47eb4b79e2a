// Plan JSON as a model or a file gives it: read into steps (each action parsed), written back and
// read again; the flag and ROI readers on their own.
#include "plan/plan.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto j = nlohmann::json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;
  (void)gw::plan::flagFromJson(j);
  (void)gw::plan::roiFromJson(j);
  const auto plan = gw::plan::planFromJson(j, "fuzz");
  if (!plan) return 0;
  const nlohmann::json back = gw::plan::planToJson(*plan);
  const auto again = gw::plan::planFromJson(back, "fuzz round trip");
  if (!again || again->steps.size() != plan->steps.size()) __builtin_trap();
  for (std::size_t i = 0; i < plan->steps.size(); ++i)
    if (again->steps[i].actionText != plan->steps[i].actionText ||
        again->steps[i].id != plan->steps[i].id)
      __builtin_trap();
  return 0;
}
