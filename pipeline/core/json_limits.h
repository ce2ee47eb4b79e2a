// Untrusted JSON text (a rosbridge frame, a plan or approval file) parsed with a bound on its
// nesting: a document nested 100,000 deep is refused while it is read, before any tree is built
// and before any recursive walk (dump, compare, schema check) could run over it. Text that is
// not valid UTF-8 is dumped with replacement characters, never with an exception.
#pragma once

#include "core/result.h"

#include <nlohmann/json.hpp>

#include <string>

namespace gw {

constexpr int kMaxJsonDepth = 64;

// The JSON value in `text`; an error names `what` and says whether the text is not JSON or is
// nested deeper than `maxDepth` levels of objects and arrays.
inline Result<nlohmann::json> parseJsonBounded(const std::string& text, const std::string& what,
                                               int maxDepth = kMaxJsonDepth) {
  bool tooDeep = false;
  const nlohmann::json::parser_callback_t limit = [&](int depth, nlohmann::json::parse_event_t event,
                                                      nlohmann::json&) {
    if (tooDeep) return false;  // keep nothing more once the limit was passed
    if ((event == nlohmann::json::parse_event_t::object_start ||
         event == nlohmann::json::parse_event_t::array_start) && depth >= maxDepth) {
      tooDeep = true;
      return false;
    }
    return true;
  };
  nlohmann::json value = nlohmann::json::parse(text, limit, false);
  if (tooDeep)
    return makeError(what + " is nested more than " + std::to_string(maxDepth) +
                     " levels deep; refused as broken or hostile");
  if (value.is_discarded()) return makeError(what + " is not valid JSON");
  return value;
}

// dump() that never throws on invalid UTF-8 (a string cut inside a character is written with
// U+FFFD in its place).
inline std::string dumpLenient(const nlohmann::json& value, int indent = -1) {
  return value.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace gw
