// Untrusted JSON text (a scene, plan, approval or session file, a model reply, a rosbridge frame)
// and CBOR (a rosbridge frame subscribed with CBOR compression) parsed with bounds on their size
// and nesting: a document nested deeper than the limit is refused while it is read, before any
// tree is built and before any recursive walk (dump, compare, copy, schema check) could run over
// it. These are the only parsers of outside JSON in the project (tests/core/json_limits_test.cpp
// fails when a source under pipeline/, widgets/ or app/ calls nlohmann's parse itself). Text that
// is not valid UTF-8 is dumped with replacement characters, never with an exception.
#pragma once

#include "core/result.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace gw {

constexpr int kMaxJsonDepth = 64;
// Larger than any file the readers accept (each bounds its own file first, 64 MiB at most).
constexpr std::size_t kMaxJsonBytes = std::size_t(256) << 20;

// The JSON value in `text`; an error names `what` and says whether the text is larger than
// `maxBytes`, nested deeper than `maxDepth` levels of objects and arrays, or not JSON (with the
// line and column where it stops being JSON).
Result<nlohmann::json> parseJsonBounded(std::string_view text, const std::string& what,
                                        int maxDepth = kMaxJsonDepth, std::size_t maxBytes = kMaxJsonBytes);

// The same parse for code written against nlohmann's `parse(text, nullptr, false)`: the value,
// or a discarded one when parseJsonBounded refuses the text (its reason is then lost; new code
// uses parseJsonBounded).
inline nlohmann::json parseJsonOrDiscarded(std::string_view text, const std::string& what,
                                           int maxDepth = kMaxJsonDepth) {
  auto parsed = parseJsonBounded(text, what, maxDepth);
  return parsed ? std::move(parsed).value() : nlohmann::json(nlohmann::json::value_t::discarded);
}

// The CBOR document (RFC 8949) in `data`: byte strings become binary values. An error names
// `what` when the bytes are not one whole CBOR document (cut short, bytes after it, a tag, a
// length that does not fit) or nest deeper than `maxDepth` arrays and maps. A declared length
// allocates nothing before its bytes are read.
Result<nlohmann::json> parseCborBounded(const std::uint8_t* data, std::size_t size, const std::string& what,
                                        int maxDepth = kMaxJsonDepth, std::size_t maxBytes = kMaxJsonBytes);

// dump() that never throws on invalid UTF-8 (a string cut inside a character, bytes from a file
// that are not text are written with U+FFFD in their place).
inline std::string dumpLenient(const nlohmann::json& value, int indent = -1) {
  return value.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace gw
