// The action grammar: any text either parses or gives an error; a parsed action's canonical text
// parses back to the same canonical text (what the operator approves is what is sent).
#include "plan/action.h"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const gw::plan::ActionParse parse = gw::plan::parseAction(text);
  if (parse.ok() == parse.error.has_value()) __builtin_trap();  // exactly one of the two
  if (!parse.ok()) return 0;
  const std::string canonical = gw::plan::formatAction(*parse.action);
  const gw::plan::ActionParse again = gw::plan::parseAction(canonical);
  if (!again.ok()) {
    std::fprintf(stderr, "canonical text does not parse: %s\n  (%s)\n", canonical.c_str(),
                 again.error->message.c_str());
    __builtin_trap();
  }
  const std::string twice = gw::plan::formatAction(*again.action);
  if (twice != canonical) {
    std::fprintf(stderr, "canonical text changes on a round trip: %s -> %s\n", canonical.c_str(),
                 twice.c_str());
    __builtin_trap();
  }
  return 0;
}
