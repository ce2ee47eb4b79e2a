// Verifier settings JSON (--settings FILE): every value either read or refused with an error.
#include "plan/verifier.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto j = nlohmann::json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;
  const auto settings = gw::plan::verifierSettingsFromJson(j);
  if (!settings) return 0;
  // What was read is written back and must read again.
  const nlohmann::json back = gw::plan::toJson(*settings);
  if (!gw::plan::verifierSettingsFromJson(back)) __builtin_trap();
  return 0;
}
