// Untrusted JSON text (a rosbridge frame, a plan or approval file) and CBOR (a rosbridge frame
// subscribed with CBOR compression) parsed with a bound on their nesting: a document nested
// 100,000 deep is refused while it is read, before any tree is built and before any recursive
// walk (dump, compare, schema check) could run over it. Text that is not valid UTF-8 is dumped
// with replacement characters, never with an exception.
#pragma once

#include "core/result.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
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

// The CBOR document (RFC 8949) in `data`: byte strings become binary values. An error names
// `what` when the bytes are not one whole CBOR document (cut short, bytes after it, a tag, a
// length that does not fit) or nest deeper than `maxDepth` arrays and maps. A declared length
// allocates nothing before its bytes are read.
inline Result<nlohmann::json> parseCborBounded(const std::uint8_t* data, std::size_t size,
                                               const std::string& what, int maxDepth = kMaxJsonDepth) {
  using Dom = nlohmann::detail::json_sax_dom_parser<nlohmann::json>;
  // The library's own tree builder, with a depth count in front of it (the reader is templated
  // on its SAX type, so these members are the ones it calls).
  struct BoundedDom : Dom {
    BoundedDom(nlohmann::json& out, int limit) : Dom(out, false), limit(limit) {}
    bool start_object(std::size_t n) { return enter() && Dom::start_object(n); }
    bool start_array(std::size_t n) { return enter() && Dom::start_array(n); }
    bool end_object() { return --depth, Dom::end_object(); }
    bool end_array() { return --depth, Dom::end_array(); }
    bool enter() {
      if (depth >= limit) tooDeep = true;
      return !tooDeep && ++depth > 0;
    }
    int limit, depth = 0;
    bool tooDeep = false;
  };
  nlohmann::json value;
  BoundedDom dom(value, maxDepth);
  bool ok = false;
  try {
    ok = nlohmann::json::sax_parse(data, data + size, &dom, nlohmann::json::input_format_t::cbor);
  } catch (const std::exception&) {
    ok = false;  // a length past what a container can hold
  }
  if (dom.tooDeep)
    return makeError(what + " is nested more than " + std::to_string(maxDepth) +
                     " levels deep; refused as broken or hostile");
  if (!ok || dom.is_errored()) return makeError(what + " is not one valid CBOR document");
  return value;
}

// dump() that never throws on invalid UTF-8 (a string cut inside a character is written with
// U+FFFD in its place).
inline std::string dumpLenient(const nlohmann::json& value, int indent = -1) {
  return value.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace gw
