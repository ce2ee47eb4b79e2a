// The one bounded parse of outside JSON and CBOR (core/json_limits.h) and the UTF-8-safe cut
// (core/encoding.h): what parses dumps without an exception and parses back to the same value;
// every cut of valid UTF-8 is valid UTF-8 and a prefix of the text.
#include "core/encoding.h"
#include "core/json_limits.h"

#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  if (auto j = gw::parseJsonBounded(text, "fuzz")) {
    const std::string dumped = gw::dumpLenient(*j);
    auto again = gw::parseJsonBounded(dumped, "fuzz again");
    if (!again || *again != *j) std::abort();  // a value that does not survive its own dump
  }
  if (auto c = gw::parseCborBounded(data, size, "fuzz")) (void)gw::dumpLenient(*c, 1);
  const bool valid = gw::isValidUtf8(text);
  for (std::size_t n = 0; n <= size && n < 64; ++n) {
    const std::string cut = gw::truncateUtf8(text, n);
    if (cut.size() > n || text.compare(0, cut.size(), cut) != 0) std::abort();
    if (valid && !gw::isValidUtf8(cut)) std::abort();
    if (valid && n >= 4 && cut.size() + 3 < std::min(n, size)) std::abort();  // cut back at most 3 bytes
  }
  return 0;
}
