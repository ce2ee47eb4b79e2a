#include "models/reply_fields.h"

#include <cmath>
#include <limits>

using nlohmann::json;

namespace gw::models {

std::string jsonKindPhrase(const json& value) {
  switch (value.type()) {
    case json::value_t::null: return "null";
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array";
    case json::value_t::string: return "a string";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float: return "a number";
    default: return "a value of no JSON type";
  }
}

const json* ReplyFields::present(const json& parent, const std::string& key) const {
  if (!parent.is_object()) return nullptr;
  const auto it = parent.find(key);
  if (it == parent.end() || it->is_null()) return nullptr;
  return &*it;
}

void ReplyFields::wrongType(const std::string& path, const json& value, const char* expected) {
  if (!problem_.empty()) return;
  problem_ = pathOf(path) + " is " + jsonKindPhrase(value) + ", not " + expected;
}

const json* ReplyFields::object(const json& parent, const std::string& key, const std::string& path) {
  const json* v = present(parent, key);
  if (v && !v->is_object()) {
    wrongType(path, *v, "an object");
    return nullptr;
  }
  return v;
}

const json* ReplyFields::array(const json& parent, const std::string& key, const std::string& path) {
  const json* v = present(parent, key);
  if (v && !v->is_array()) {
    wrongType(path, *v, "an array");
    return nullptr;
  }
  return v;
}

std::optional<std::string> ReplyFields::text(const json& parent, const std::string& key, const std::string& path) {
  const json* v = present(parent, key);
  if (!v) return std::nullopt;
  if (!v->is_string()) {
    wrongType(path, *v, "a string");
    return std::nullopt;
  }
  return v->get<std::string>();
}

std::optional<int> ReplyFields::count(const json& parent, const std::string& key, const std::string& path) {
  const json* v = present(parent, key);
  if (!v) return std::nullopt;
  if (v->is_number_unsigned() && v->get<std::uint64_t>() <= std::uint64_t(std::numeric_limits<int>::max()))
    return static_cast<int>(v->get<std::uint64_t>());
  if (v->is_number_integer() && v->get<std::int64_t>() >= 0 &&
      v->get<std::int64_t>() <= std::numeric_limits<int>::max())
    return static_cast<int>(v->get<std::int64_t>());
  if (v->is_number_float()) {
    const double d = v->get<double>();
    if (std::isfinite(d) && d >= 0 && d <= std::numeric_limits<int>::max() && std::floor(d) == d)
      return static_cast<int>(d);
  }
  wrongType(path, *v, "a token count (a whole number from 0)");
  return std::nullopt;
}

std::optional<bool> ReplyFields::flag(const json& parent, const std::string& key, const std::string& path) {
  const json* v = present(parent, key);
  if (!v) return std::nullopt;
  if (!v->is_boolean()) {
    wrongType(path, *v, "true or false");
    return std::nullopt;
  }
  return v->get<bool>();
}

}  // namespace gw::models
