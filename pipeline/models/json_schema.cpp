#include "models/json_schema.h"
#include "core/encoding.h"
#include "core/json_limits.h"

#include "core/files.h"

#include <cmath>
#include <limits>

using nlohmann::json;

namespace gw::models {

std::string jsonPointerToken(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

namespace {

// Deep enough for any real schema or answer; a $ref cycle or a hostile value stops here.
constexpr int kMaxDepth = 128;
constexpr std::size_t kAlternativeProblems = 8;

std::size_t utf8Length(const std::string& s) {
  std::size_t n = 0;
  for (unsigned char c : s)
    if ((c & 0xC0) != 0x80) ++n;
  return n;
}

std::string shortJson(const json& v, std::size_t limit = 40) {
  std::string text = v.dump(-1, ' ', false, json::error_handler_t::replace);
  if (text.size() > limit) text = truncateUtf8(text, limit) + "...";
  return text;
}

bool isWholeNumber(const json& v) {
  if (v.is_number_integer()) return true;
  if (!v.is_number_float()) return false;
  const double d = v.get<double>();
  return std::isfinite(d) && std::floor(d) == d;
}

bool matchesType(const json& v, const std::string& type) {
  if (type == "null") return v.is_null();
  if (type == "boolean") return v.is_boolean();
  if (type == "integer") return isWholeNumber(v);
  if (type == "number") return v.is_number();
  if (type == "string") return v.is_string();
  if (type == "array") return v.is_array();
  if (type == "object") return v.is_object();
  return false;
}

class Validator {
 public:
  Validator(const json& root, std::size_t maxProblems, std::vector<std::string>& out)
      : root_(root), max_(maxProblems), out_(out) {}

  void check(const json& v, const json& s, const std::string& path, int depth);

 private:
  bool full() const { return out_.size() >= max_; }
  void problem(const std::string& path, const std::string& message) {
    if (!full()) out_.push_back("at " + (path.empty() ? std::string("(root)") : path) + ": " + message);
  }
  void checkType(const json& v, const json& s, const std::string& path);
  void checkObject(const json& v, const json& s, const std::string& path, int depth);
  void checkArray(const json& v, const json& s, const std::string& path, int depth);
  void checkScalar(const json& v, const json& s, const std::string& path);
  void checkCombinators(const json& v, const json& s, const std::string& path, int depth);
  std::vector<std::string> tryAlternative(const json& v, const json& s, const std::string& path,
                                          int depth) const;
  bool typeFits(const json& v, const json& s) const;

  const json& root_;
  std::size_t max_;
  std::vector<std::string>& out_;
};

void Validator::check(const json& v, const json& s, const std::string& path, int depth) {
  if (full()) return;
  if (depth > kMaxDepth) return problem(path, "nested deeper than " + std::to_string(kMaxDepth));
  if (s.is_boolean()) {
    if (!s.get<bool>()) problem(path, "no value is allowed here");
    return;
  }
  if (!s.is_object()) return;
  if (auto ref = s.find("$ref"); ref != s.end() && ref->is_string()) {
    const json* target = resolveSchemaRef(root_, ref->get<std::string>());
    if (!target) return problem(path, "schema error: unresolved reference " + ref->get<std::string>());
    check(v, *target, path, depth + 1);
  }
  if (v.is_null() && s.value("nullable", false)) return;
  checkType(v, s, path);
  if (auto e = s.find("enum"); e != s.end() && e->is_array()) {
    bool found = false;
    for (const auto& option : *e) found = found || option == v;
    if (!found) {
      std::string list;
      for (std::size_t i = 0; i < e->size() && i < 8; ++i) list += (i ? ", " : "") + shortJson((*e)[i]);
      if (e->size() > 8) list += ", ...";
      problem(path, shortJson(v) + " is not one of " + list);
    }
  }
  if (auto c = s.find("const"); c != s.end() && *c != v)
    problem(path, shortJson(v) + " is not the required value " + shortJson(*c));
  if (v.is_object()) checkObject(v, s, path, depth);
  if (v.is_array()) checkArray(v, s, path, depth);
  checkScalar(v, s, path);
  checkCombinators(v, s, path, depth);
}

void Validator::checkType(const json& v, const json& s, const std::string& path) {
  auto t = s.find("type");
  if (t == s.end()) return;
  if (t->is_string()) {
    if (!matchesType(v, t->get<std::string>()))
      problem(path, "expected " + t->get<std::string>() + ", got " + jsonTypeName(v));
    return;
  }
  if (!t->is_array()) return;
  std::string names;
  for (const auto& name : *t) {
    if (name.is_string() && matchesType(v, name.get<std::string>())) return;
    if (name.is_string()) names += (names.empty() ? "" : " or ") + name.get<std::string>();
  }
  problem(path, "expected " + names + ", got " + jsonTypeName(v));
}

void Validator::checkObject(const json& v, const json& s, const std::string& path, int depth) {
  if (auto req = s.find("required"); req != s.end() && req->is_array())
    for (const auto& name : *req)
      if (name.is_string() && !v.contains(name.get<std::string>()))
        problem(path, "missing required property '" + name.get<std::string>() + "'");
  const auto props = s.find("properties");
  const auto extra = s.find("additionalProperties");
  for (auto it = v.begin(); it != v.end() && !full(); ++it) {
    const std::string childPath = path + "/" + jsonPointerToken(it.key());
    if (props != s.end() && props->is_object() && props->contains(it.key())) {
      check(it.value(), (*props)[it.key()], childPath, depth + 1);
    } else if (extra != s.end()) {
      if (extra->is_boolean() && !extra->get<bool>())
        problem(path, "unexpected property '" + it.key() + "'");
      else if (extra->is_object())
        check(it.value(), *extra, childPath, depth + 1);
    }
  }
}

void Validator::checkArray(const json& v, const json& s, const std::string& path, int depth) {
  if (auto m = s.find("minItems"); m != s.end() && m->is_number() && v.size() < m->get<double>())
    problem(path, "has " + std::to_string(v.size()) + " items, fewer than " + shortJson(*m));
  if (auto m = s.find("maxItems"); m != s.end() && m->is_number() && v.size() > m->get<double>())
    problem(path, "has " + std::to_string(v.size()) + " items, more than " + shortJson(*m));
  if (auto items = s.find("items"); items != s.end() && (items->is_object() || items->is_boolean()))
    for (std::size_t i = 0; i < v.size() && !full(); ++i)
      check(v[i], *items, path + "/" + std::to_string(i), depth + 1);
}

void Validator::checkScalar(const json& v, const json& s, const std::string& path) {
  if (v.is_string()) {
    const std::size_t n = utf8Length(v.get_ref<const std::string&>());
    if (auto m = s.find("minLength"); m != s.end() && m->is_number() && n < m->get<double>())
      problem(path, "is " + std::to_string(n) + " characters long, shorter than " + shortJson(*m));
    if (auto m = s.find("maxLength"); m != s.end() && m->is_number() && n > m->get<double>())
      problem(path, "is " + std::to_string(n) + " characters long, longer than " + shortJson(*m));
  }
  if (!v.is_number()) return;
  const double d = v.get<double>();
  auto bound = [&](const char* key, bool (*fails)(double, double), const char* words) {
    if (auto m = s.find(key); m != s.end() && m->is_number() && fails(d, m->get<double>()))
      problem(path, shortJson(v) + " is " + words + " " + shortJson(*m));
  };
  bound("minimum", [](double x, double b) { return x < b; }, "less than the minimum");
  bound("maximum", [](double x, double b) { return x > b; }, "more than the maximum");
  bound("exclusiveMinimum", [](double x, double b) { return x <= b; }, "not more than");
  bound("exclusiveMaximum", [](double x, double b) { return x >= b; }, "not less than");
}

std::vector<std::string> Validator::tryAlternative(const json& v, const json& s,
                                                   const std::string& path, int depth) const {
  std::vector<std::string> problems;
  Validator sub(root_, kAlternativeProblems, problems);
  sub.check(v, s, path, depth + 1);
  return problems;
}

// An alternative whose declared type fits the value is the one the author most likely meant, so
// its problems are the helpful ones to report.
bool Validator::typeFits(const json& v, const json& s) const {
  const json* node = &s;
  for (int hops = 0; node->is_object() && node->contains("$ref") && hops < 16; ++hops) {
    const json* next = resolveSchemaRef(root_, node->value("$ref", std::string()));
    if (!next) return false;
    node = next;
  }
  if (!node->is_object()) return true;
  auto t = node->find("type");
  if (t == node->end()) return true;
  if (t->is_string()) return matchesType(v, t->get<std::string>());
  if (t->is_array())
    for (const auto& name : *t)
      if (name.is_string() && matchesType(v, name.get<std::string>())) return true;
  return false;
}

void Validator::checkCombinators(const json& v, const json& s, const std::string& path, int depth) {
  if (auto all = s.find("allOf"); all != s.end() && all->is_array())
    for (const auto& sub : *all) check(v, sub, path, depth + 1);
  if (auto n = s.find("not"); n != s.end() && tryAlternative(v, *n, path, depth).empty())
    problem(path, "matches a schema it must not match");
  for (const char* key : {"anyOf", "oneOf"}) {
    auto alts = s.find(key);
    if (alts == s.end() || !alts->is_array() || alts->empty()) continue;
    std::vector<std::size_t> matching;
    std::vector<std::string> closest;
    int closestScore = std::numeric_limits<int>::max();
    for (std::size_t i = 0; i < alts->size(); ++i) {
      auto problems = tryAlternative(v, (*alts)[i], path, depth);
      if (problems.empty()) {
        matching.push_back(i);
        if (std::string(key) == "anyOf") break;
        continue;
      }
      const int score = (typeFits(v, (*alts)[i]) ? 0 : 1000) + static_cast<int>(problems.size());
      if (score < closestScore) closestScore = score, closest = std::move(problems);
    }
    const std::string count = std::to_string(alts->size());
    if (matching.empty())
      problem(path, "matches none of the " + count + " allowed forms; the closest fails " +
                        (closest.empty() ? std::string("too") : closest.front()));
    else if (std::string(key) == "oneOf" && matching.size() > 1)
      problem(path, "matches " + std::to_string(matching.size()) + " of the " + count +
                        " forms, exactly one is allowed");
  }
}

void stripExtensions(json& node, int depth) {
  if (depth > kMaxDepth) return;
  if (node.is_object()) {
    for (auto it = node.begin(); it != node.end();) {
      if (it.key().rfind("x-", 0) == 0) it = node.erase(it);
      else stripExtensions(*it++, depth + 1);
    }
  } else if (node.is_array()) {
    for (auto& child : node) stripExtensions(child, depth + 1);
  }
}

}  // namespace

std::string jsonTypeName(const json& value) {
  switch (value.type()) {
    case json::value_t::null: return "null";
    case json::value_t::boolean: return "boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned: return "integer";
    case json::value_t::number_float: return "number";
    case json::value_t::string: return "string";
    case json::value_t::array: return "array";
    case json::value_t::object: return "object";
    default: return "unknown";
  }
}

const json* resolveSchemaRef(const json& root, const std::string& ref) {
  if (ref == "#") return &root;
  if (ref.rfind("#/", 0) != 0) return nullptr;
  try {
    const json::json_pointer pointer(ref.substr(1));
    if (!root.contains(pointer)) return nullptr;
    return &root.at(pointer);
  } catch (const json::exception&) {
    return nullptr;
  }
}

Result<JsonSchema> JsonSchema::fromJson(json schema, std::string origin) {
  if (!schema.is_object() && !schema.is_boolean())
    return makeError(origin + ": a JSON Schema must be an object, not " + jsonTypeName(schema));
  return JsonSchema(std::move(schema), std::move(origin));
}

Result<JsonSchema> JsonSchema::load(const std::string& path) {
  auto text = readFile(path, 64ull * 1024 * 1024);
  if (!text) return Error{text.error()};
  auto schema = parseJsonBounded(*text, path);
  if (!schema) return Error{schema.error()};
  return fromJson(std::move(schema).value(), path);
}

std::vector<std::string> JsonSchema::validate(const json& value, std::size_t maxProblems) const {
  std::vector<std::string> problems;
  if (maxProblems == 0) return problems;
  Validator(schema_, maxProblems, problems).check(value, schema_, "", 0);
  return problems;
}

json schemaForServer(const json& schema) {
  json copy = schema;
  stripExtensions(copy, 0);
  if (copy.is_object()) copy.erase("$schema");  // some servers refuse the meta-schema keyword
  return copy;
}

}  // namespace gw::models
