#include "models/answer.h"
#include "core/json_limits.h"
#include "core/numbers.h"

#include "models/json_schema.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>

using nlohmann::json;

namespace gw::models {

namespace {

constexpr int kMaxSchemaDepth = 64;

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return {};
  const auto last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

// Reasoning models put their thoughts, braces and all, before the answer.
std::string withoutThinkBlocks(const std::string& raw) {
  std::string out;
  std::size_t pos = 0;
  while (true) {
    const auto open = raw.find("<think>", pos);
    if (open == std::string::npos) break;
    const auto close = raw.find("</think>", open);
    if (close == std::string::npos) break;
    out.append(raw, pos, open - pos);
    pos = close + 8;
  }
  out.append(raw, pos, std::string::npos);
  return out;
}

struct Span {
  std::size_t end = std::string::npos;  // one past the closing brace; npos when unbalanced
  int depth = 0;                        // deepest nesting of {} and [] inside
};

Span balancedObject(const std::string& text, std::size_t start) {
  Span span;
  int braces = 0, nesting = 0;
  bool inString = false, escaped = false;
  for (std::size_t i = start; i < text.size(); ++i) {
    const char c = text[i];
    if (inString) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') inString = false;
      continue;
    }
    if (c == '"') inString = true;
    else if (c == '{' || c == '[') {
      if (c == '{') ++braces;
      span.depth = std::max(span.depth, ++nesting);
    } else if (c == '}' || c == ']') {
      --nesting;
      if (c == '}' && --braces == 0) {
        span.end = i + 1;
        return span;
      }
    }
  }
  return span;
}

std::vector<std::string> fencedBlocks(const std::string& text) {
  std::vector<std::string> blocks;
  std::size_t pos = 0;
  while (blocks.size() < 16) {
    const auto open = text.find("```", pos);
    if (open == std::string::npos) break;
    const auto lineEnd = text.find('\n', open);
    if (lineEnd == std::string::npos) break;
    const auto close = text.find("```", lineEnd);
    if (close == std::string::npos) break;
    blocks.push_back(trim(text.substr(lineEnd + 1, close - lineEnd - 1)));
    pos = close + 3;
  }
  return blocks;
}

struct Search {
  const AnswerLimits& limits;
  std::string firstProblem;

  // Parses `candidate` if it is one balanced object within the nesting limit.
  bool tryParse(const std::string& candidate, json& out) {
    if (candidate.empty() || candidate.front() != '{') return false;
    const Span span = balancedObject(candidate, 0);
    if (span.depth > limits.maxDepth) {
      note("its JSON is nested " + std::to_string(span.depth) + " levels deep, more than the limit of " +
           std::to_string(limits.maxDepth));
      return false;
    }
    auto parsed = parseJsonBounded(candidate, "its JSON");  // a number like 1e400 is an error too
    if (!parsed) {  // "its JSON is not valid JSON (where and why)", or nested too deep
      const std::string& e = parsed.error();
      const std::string invalid = "its JSON is not valid JSON";
      note(e.rfind(invalid, 0) == 0 ? "its JSON does not parse" + e.substr(invalid.size()) : e);
      return false;
    }
    json value = std::move(parsed).value();
    if (!value.is_object()) return false;
    out = std::move(value);
    return true;
  }
  void note(std::string problem) {
    if (firstProblem.empty()) firstProblem = std::move(problem);
  }
};

std::string canonicalKey(const std::string& key) {
  std::string out;
  for (unsigned char c : key)
    if (std::isalnum(c)) out += static_cast<char>(std::tolower(c));
  return out;
}

const json& resolved(const json& schema, const json& root) {
  const json* node = &schema;
  for (int hops = 0; node->is_object() && node->contains("$ref") && hops < 16; ++hops) {
    const auto& ref = (*node)["$ref"];
    const json* next = ref.is_string() ? resolveSchemaRef(root, ref.get<std::string>()) : nullptr;
    if (!next) break;
    node = next;
  }
  return *node;
}

std::set<std::string> declaredTypes(const json& s) {
  std::set<std::string> types;
  if (!s.is_object()) return types;
  auto t = s.find("type");
  if (t == s.end()) return types;
  if (t->is_string()) types.insert(t->get<std::string>());
  if (t->is_array())
    for (const auto& name : *t)
      if (name.is_string()) types.insert(name.get<std::string>());
  return types;
}

bool numberFromText(const std::string& text, double& out) {
  std::string s = trim(text);
  bool percent = !s.empty() && s.back() == '%';
  if (percent) s = trim(s.substr(0, s.size() - 1));
  if (s.empty() || s.size() > 64) return false;
  const auto d = parseDouble(s);
  if (!d) return false;
  out = percent ? *d / 100.0 : *d;
  return true;
}

void normalizeNumber(json& v, bool wantInteger) {
  if (v.is_object())  // {"Value": 0.8} or {"value": 0.8, "reason": "..."}
    for (auto it = v.begin(); it != v.end(); ++it)
      if (canonicalKey(it.key()) == "value") {
        json inner = it.value();
        v = std::move(inner);
        break;
      }
  double d = 0;
  if (v.is_string() && numberFromText(v.get<std::string>(), d)) v = d;
  if (wantInteger && v.is_boolean()) v = v.get<bool>() ? 1 : 0;
  if (wantInteger && v.is_number_float()) {
    d = v.get<double>();
    if (std::floor(d) == d && std::fabs(d) < 1e15) v = static_cast<long long>(d);
  }
}

// A 0/1 flag written as a word: "complete", "done", "yes", "true" -> 1; their opposites -> 0.
bool isZeroOneFlag(const json& s) {
  const auto e = s.find("enum");
  return e != s.end() && *e == json::array({0, 1});
}

void normalizeFlagWord(json& v) {
  if (!v.is_string()) return;
  const std::string word = canonicalKey(v.get<std::string>());
  static const std::set<std::string> yes = {"true", "yes", "complete", "completed", "done", "finished", "y"};
  static const std::set<std::string> no = {"false",   "no",         "incomplete", "notcomplete", "notdone",
                                           "pending", "inprogress", "continue",   "unfinished",  "n"};
  if (yes.count(word)) v = 1;
  else if (no.count(word)) v = 0;
}

// A coordinate list written as one string: "[0.45, 0.10, 0.30]" or "0.45, 0.10, 0.30".
void normalizeNumberListText(json& v, const json& s, const json& root) {
  if (!v.is_string()) return;
  const auto items = s.find("items");
  if (items == s.end() || !declaredTypes(resolved(*items, root)).count("number")) return;
  std::string text = trim(v.get<std::string>());
  if (text.size() > 256) return;
  if (text.size() >= 2 && ((text.front() == '[' && text.back() == ']') || (text.front() == '(' && text.back() == ')')))
    text = text.substr(1, text.size() - 2);
  json list = json::array();
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto comma = text.find(',', start);
    const std::string token = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    double d = 0;
    if (!numberFromText(token, d)) return;
    list.push_back(d);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  v = std::move(list);
}

void renameVariants(json& v, const json& properties) {
  std::map<std::string, std::string> byCanonical;
  for (auto it = properties.begin(); it != properties.end(); ++it) {
    byCanonical.emplace(canonicalKey(it.key()), it.key());
    if (auto aliases = it.value().find("x-aliases"); it.value().is_object() && aliases != it.value().end() &&
                                                      aliases->is_array())
      for (const auto& alias : *aliases)
        if (alias.is_string()) byCanonical.emplace(canonicalKey(alias.get<std::string>()), it.key());
  }
  std::vector<std::string> keys;
  for (auto it = v.begin(); it != v.end(); ++it) keys.push_back(it.key());
  for (const auto& key : keys) {
    if (properties.contains(key)) continue;
    auto target = byCanonical.find(canonicalKey(key));
    if (target == byCanonical.end() || v.contains(target->second)) continue;
    v[target->second] = std::move(v[key]);
    v.erase(key);
  }
}

json pointFromObject(const json& v) {
  json point = json::array();
  for (const char* axis : {"x", "y", "z"}) {
    const json* found = nullptr;
    for (auto it = v.begin(); it != v.end(); ++it)
      if (canonicalKey(it.key()) == axis) found = &it.value();
    if (!found) return nullptr;
    point.push_back(*found);
  }
  return point;
}

void normalize(json& v, const json& schemaNode, const json& root, int depth) {
  if (depth > kMaxSchemaDepth) return;
  const json& s = resolved(schemaNode, root);
  if (!s.is_object()) return;
  for (const char* key : {"anyOf", "oneOf"})
    if (auto alts = s.find(key); alts != s.end() && alts->is_array())
      for (const auto& alt : *alts) {
        const auto types = declaredTypes(resolved(alt, root));
        if (types.empty() || types.count(jsonTypeName(v)) ||
            (types.count("number") && v.is_number())) {
          normalize(v, alt, root, depth + 1);
          break;
        }
      }
  const auto types = declaredTypes(s);
  if (types.count("integer") && isZeroOneFlag(s)) normalizeFlagWord(v);
  if (types.count("array") && !types.count("string")) normalizeNumberListText(v, s, root);
  if ((types.count("number") || types.count("integer")) && !types.count("string") && !types.count("object"))
    normalizeNumber(v, types.count("integer") && !types.count("number"));
  if (types.count("boolean") && v.is_string()) {
    const std::string text = canonicalKey(v.get<std::string>());
    if (text == "true" || text == "false") v = text == "true";
  }
  if (types.count("array") && v.is_object()) {
    json point = pointFromObject(v);
    if (!point.is_null()) v = std::move(point);
  }
  if (v.is_object()) {
    if (auto props = s.find("properties"); props != s.end() && props->is_object()) {
      renameVariants(v, *props);
      for (auto it = props->begin(); it != props->end(); ++it)
        if (v.contains(it.key())) normalize(v[it.key()], it.value(), root, depth + 1);
    }
  }
  if (v.is_array())
    if (auto items = s.find("items"); items != s.end())
      for (auto& element : v) normalize(element, *items, root, depth + 1);
}

}  // namespace

std::string excerpt(const std::string& text, std::size_t maxChars) {
  std::string out;
  for (unsigned char c : text) {
    if (out.size() >= maxChars) break;
    if (c == '\n' || c == '\r' || c == '\t') {
      if (!out.empty() && out.back() != ' ') out += ' ';
    } else if (c < 0x20 || c == 0x7F) {
      out += '?';
    } else {
      out += static_cast<char>(c);
    }
  }
  if (out.size() < text.size()) {
    while (!out.empty() && (static_cast<unsigned char>(out.back()) & 0xC0) == 0x80) out.pop_back();
    if (!out.empty() && (static_cast<unsigned char>(out.back()) & 0x80)) out.pop_back();
    out += "...";
  }
  return trim(out);
}

Result<json> extractJsonObject(const std::string& raw, const AnswerLimits& limits) {
  if (raw.size() > limits.maxChars)
    return makeError("the answer is " + std::to_string(raw.size()) + " characters long, more than the limit of " +
                     std::to_string(limits.maxChars));
  const std::string text = withoutThinkBlocks(raw);
  if (trim(text).empty()) return makeError("the answer is empty");
  Search search{limits, {}};
  json value;
  if (search.tryParse(trim(text), value)) return value;
  for (const auto& block : fencedBlocks(text))
    if (search.tryParse(block, value)) return value;
  int tried = 0;
  for (std::size_t pos = text.find('{'); pos != std::string::npos && tried < limits.maxCandidates;
       pos = text.find('{', pos + 1), ++tried) {
    const Span span = balancedObject(text, pos);
    if (span.end == std::string::npos) continue;
    if (search.tryParse(text.substr(pos, span.end - pos), value)) return value;
  }
  if (!search.firstProblem.empty()) return makeError("the answer holds an object but " + search.firstProblem);
  return makeError("the answer holds no JSON object");
}

json normalizeToSchema(json value, const json& schema) {
  normalize(value, schema, schema, 0);
  return value;
}

AnswerCheck interpretAnswer(const std::string& raw, const json& schema, const std::string& origin,
                            const AnswerLimits& limits) {
  AnswerCheck check;
  auto extracted = extractJsonObject(raw, limits);
  if (schema.is_null()) {
    if (extracted) check.parsed = std::move(extracted.value());
    return check;
  }
  if (!extracted) {
    check.error = "unparsable answer: " + origin + " answered, but " + extracted.error() +
                  " (it begins: '" + excerpt(raw, 80) + "')";
    return check;
  }
  check.parsed = normalizeToSchema(std::move(extracted.value()), schema);
  const std::string title = schema.is_object() ? schema.value("title", std::string("the requested schema"))
                                                : std::string("the requested schema");
  auto validator = JsonSchema::fromJson(schema, title);
  if (!validator) {
    check.error = "schema violation: " + validator.error();
    return check;
  }
  const auto problems = validator->validate(check.parsed, 6);
  if (problems.empty()) return check;
  check.error = "schema violation: the answer of " + origin + " does not match " + title + ": ";
  for (std::size_t i = 0; i < problems.size() && i < 5; ++i) check.error += (i ? "; " : "") + problems[i];
  if (problems.size() > 5) check.error += "; and more";
  return check;
}

}  // namespace gw::models
