// The bounded JSON and CBOR parses (see the header): nlohmann's own tree builder behind a SAX
// front that counts the nesting and stops the parse at once when it passes the limit, so a
// document nested a million deep costs a few bytes of stack and no tree at all.
#include "core/json_limits.h"

#include <exception>

namespace gw {
namespace {

using Dom = nlohmann::detail::json_sax_dom_parser<nlohmann::json>;

// The reader is templated on its SAX type, so these members are the ones it calls.
struct BoundedDom : Dom {
  BoundedDom(nlohmann::json& out, int limit) : Dom(out, false), limit(limit) {}
  bool start_object(std::size_t n) { return enter() && Dom::start_object(n); }
  bool start_array(std::size_t n) { return enter() && Dom::start_array(n); }
  bool end_object() { return --depth, Dom::end_object(); }
  bool end_array() { return --depth, Dom::end_array(); }
  bool parse_error(std::size_t position, const std::string& token, const nlohmann::detail::exception& e) {
    // "[json.exception.parse_error.101] parse error at line 1, column 4: ..." without the tag.
    message = e.what();
    if (const auto close = message.find("] "); message.rfind("[json.exception", 0) == 0 && close != std::string::npos)
      message.erase(0, close + 2);
    return Dom::parse_error(position, token, e);
  }
  bool enter() {
    if (depth >= limit) tooDeep = true;
    return !tooDeep && ++depth > 0;
  }
  int limit, depth = 0;
  bool tooDeep = false;
  std::string message;
};

std::string tooDeepMessage(const std::string& what, int maxDepth) {
  return what + " is nested more than " + std::to_string(maxDepth) + " levels deep; refused as broken or hostile";
}

std::string tooLargeMessage(const std::string& what, std::size_t size, std::size_t maxBytes) {
  return what + " is " + std::to_string(size) + " bytes, more than the " + std::to_string(maxBytes) +
         " this reader accepts";
}

}  // namespace

Result<nlohmann::json> parseJsonBounded(std::string_view text, const std::string& what, int maxDepth,
                                        std::size_t maxBytes) {
  if (text.size() > maxBytes) return makeError(tooLargeMessage(what, text.size(), maxBytes));
  nlohmann::json value;
  BoundedDom dom(value, maxDepth);
  bool ok = false;
  try {
    ok = nlohmann::json::sax_parse(text.begin(), text.end(), &dom);
  } catch (const std::exception& e) {  // the DOM builder's own limits (none expected)
    dom.message = e.what();
  }
  if (dom.tooDeep) return makeError(tooDeepMessage(what, maxDepth));
  if (!ok || dom.is_errored())
    return makeError(what + " is not valid JSON" + (dom.message.empty() ? "" : " (" + dom.message + ")"));
  return value;
}

Result<nlohmann::json> parseCborBounded(const std::uint8_t* data, std::size_t size, const std::string& what,
                                        int maxDepth, std::size_t maxBytes) {
  if (size > maxBytes) return makeError(tooLargeMessage(what, size, maxBytes));
  nlohmann::json value;
  BoundedDom dom(value, maxDepth);
  bool ok = false;
  try {
    ok = nlohmann::json::sax_parse(data, data + size, &dom, nlohmann::json::input_format_t::cbor);
  } catch (const std::exception&) {
    ok = false;  // a length past what a container can hold
  }
  if (dom.tooDeep) return makeError(tooDeepMessage(what, maxDepth));
  if (!ok || dom.is_errored()) return makeError(what + " is not one valid CBOR document");
  return value;
}

}  // namespace gw
