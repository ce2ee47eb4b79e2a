#include "prompts/text_template.h"

#include <cmath>
#include <set>

using nlohmann::json;

namespace gw::prompts {

namespace {
constexpr int kMaxNesting = 32;
constexpr std::size_t kMaxOutputBytes = 4u << 20;
constexpr std::size_t kMaxTemplateBytes = 1u << 20;
}  // namespace

struct TextTemplate::Node {
  enum class Kind { Text, Value, Section, Inverted } kind = Kind::Text;
  std::string text;  // literal text, or the name
  int line = 0;
  std::vector<Node> children;
};

namespace {

using Node = TextTemplate::Node;

bool blank(const std::string& s, std::size_t from, std::size_t to) {
  for (std::size_t i = from; i < to; ++i)
    if (s[i] != ' ' && s[i] != '\t' && s[i] != '\r') return false;
  return true;
}

struct Parser {
  const std::string& text;
  const std::string& origin;
  int firstLine;
  std::size_t lineCursor = 0;
  int line;

  int lineAt(std::size_t pos) {
    for (; lineCursor < pos && lineCursor < text.size(); ++lineCursor)
      if (text[lineCursor] == '\n') ++line;
    return line;
  }
  Error fail(std::size_t pos, const std::string& message) {
    return makeError(origin + " line " + std::to_string(lineAt(pos)) + ": " + message);
  }

  // Parses from `pos` until the closing tag of `open` (or the end when `open` is empty).
  Result<std::vector<Node>> parseUntil(std::size_t& pos, const std::string& open, int depth, int openLine) {
    std::vector<Node> nodes;
    std::string literal;
    auto flush = [&] {
      if (!literal.empty()) nodes.push_back({Node::Kind::Text, std::move(literal), 0, {}});
      literal.clear();
    };
    while (pos < text.size()) {
      const auto tag = text.find("{{", pos);
      if (tag == std::string::npos) {
        literal += text.substr(pos);
        pos = text.size();
        break;
      }
      const auto close = text.find("}}", tag + 2);
      if (close == std::string::npos) return fail(tag, "'{{' without a closing '}}'");
      std::string inner = text.substr(tag + 2, close - tag - 2);
      const char sigil = inner.empty() ? ' ' : inner.front();
      const bool block = sigil == '#' || sigil == '^' || sigil == '/' || sigil == '!';
      std::string name = block ? inner.substr(1) : inner;
      name.erase(0, name.find_first_not_of(" \t"));
      name.erase(name.find_last_not_of(" \t") + 1);
      std::size_t next = close + 2;
      const auto lineStart = text.rfind('\n', tag == 0 ? 0 : tag - 1);
      const std::size_t from = (lineStart == std::string::npos || tag == 0) ? 0 : lineStart + 1;
      const auto lineEnd = text.find('\n', next);
      const std::size_t to = lineEnd == std::string::npos ? text.size() : lineEnd;
      const bool standalone = block && from >= pos && blank(text, from, tag) && blank(text, next, to);
      literal += text.substr(pos, (standalone ? from : tag) - pos);
      if (standalone) next = lineEnd == std::string::npos ? text.size() : lineEnd + 1;
      const int tagLine = lineAt(tag);
      pos = next;
      if (sigil == '!') continue;
      if (name.empty() && sigil != '!') return fail(tag, "a tag without a name");
      if (sigil == '/') {
        if (name != open) return fail(tag, open.empty() ? "{{/" + name + "}} closes nothing"
                                                        : "{{/" + name + "}} where {{/" + open + "}} was expected");
        flush();
        return nodes;
      }
      flush();
      if (sigil == '#' || sigil == '^') {
        if (depth >= kMaxNesting) return fail(tag, "sections nested deeper than " + std::to_string(kMaxNesting));
        auto children = parseUntil(pos, name, depth + 1, tagLine);
        if (!children) return Error{children.error()};
        nodes.push_back({sigil == '#' ? Node::Kind::Section : Node::Kind::Inverted, name, tagLine,
                         std::move(children.value())});
      } else {
        nodes.push_back({Node::Kind::Value, name, tagLine, {}});
      }
    }
    if (!open.empty())
      return makeError(origin + " line " + std::to_string(openLine) + ": {{#" + open + "}} is never closed");
    flush();
    return nodes;
  }
};

const json* lookup(const std::vector<const json*>& stack, const std::string& name) {
  if (name == ".") return stack.back();
  std::vector<std::string> parts;
  for (std::size_t start = 0;;) {
    const auto dot = name.find('.', start);
    parts.push_back(name.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  for (auto it = stack.rbegin(); it != stack.rend(); ++it) {
    if (!(*it)->is_object() || !(*it)->contains(parts[0])) continue;
    const json* node = &(**it)[parts[0]];
    for (std::size_t i = 1; i < parts.size(); ++i) {
      if (!node->is_object() || !node->contains(parts[i])) return nullptr;
      node = &(*node)[parts[i]];
    }
    return node;
  }
  return nullptr;
}

bool truthy(const json* v) {
  if (!v || v->is_null()) return false;
  if (v->is_boolean()) return v->get<bool>();
  if (v->is_string()) return !v->get_ref<const std::string&>().empty();
  if (v->is_array()) return !v->empty();
  return true;
}

std::string valueText(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_null()) return "";
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (std::isfinite(d) && std::floor(d) == d && std::fabs(d) < 1e15)  // 10.0 reads "10" in a prompt
      return std::to_string(static_cast<long long>(d));
  }
  return v.dump(-1, ' ', false, json::error_handler_t::replace);
}

struct Renderer {
  const std::string& origin;
  std::vector<const json*> stack;
  std::string out;

  Status render(const std::vector<Node>& nodes) {
    for (const auto& node : nodes) {
      if (out.size() > kMaxOutputBytes)
        return makeError(origin + ": the filled template is larger than " + std::to_string(kMaxOutputBytes) + " bytes");
      if (node.kind == Node::Kind::Text) {
        out += node.text;
        continue;
      }
      const json* value = lookup(stack, node.text);
      if (node.kind == Node::Kind::Value) {
        if (!value) return makeError(origin + " line " + std::to_string(node.line) + ": no value for {{" + node.text + "}}");
        out += valueText(*value);
      } else if (node.kind == Node::Kind::Inverted) {
        if (!truthy(value))
          if (auto st = render(node.children); !st) return st;
      } else if (truthy(value)) {
        if (auto st = section(*value, node.children); !st) return st;
      }
    }
    return {};
  }
  Status section(const json& value, const std::vector<Node>& children) {
    if (!value.is_array()) {
      stack.push_back(&value);
      auto st = render(children);
      stack.pop_back();
      return st;
    }
    for (const auto& element : value) {
      stack.push_back(&element);
      auto st = render(children);
      stack.pop_back();
      if (!st) return st;
    }
    return {};
  }
};

void collectNames(const std::vector<Node>& nodes, std::vector<std::string>& out, std::set<std::string>& seen) {
  for (const auto& node : nodes) {
    if (node.kind == Node::Kind::Text) continue;
    if (seen.insert(node.text).second) out.push_back(node.text);
    collectNames(node.children, out, seen);
  }
}

}  // namespace

Result<TextTemplate> TextTemplate::parse(const std::string& text, const std::string& origin, int firstLine) {
  if (text.size() > kMaxTemplateBytes)
    return makeError(origin + ": the template is larger than " + std::to_string(kMaxTemplateBytes) + " bytes");
  Parser parser{text, origin, firstLine, 0, firstLine};
  std::size_t pos = 0;
  auto nodes = parser.parseUntil(pos, "", 0, firstLine);
  if (!nodes) return Error{nodes.error()};
  TextTemplate t;
  t.nodes_ = std::make_shared<const std::vector<Node>>(std::move(nodes.value()));
  t.origin_ = origin;
  return t;
}

Result<std::string> TextTemplate::render(const json& context) const {
  Renderer renderer{origin_, {&context}, {}};
  if (!nodes_) return std::string();
  if (auto st = renderer.render(*nodes_); !st) return Error{st.error()};
  return std::move(renderer.out);
}

std::vector<std::string> TextTemplate::names() const {
  std::vector<std::string> out;
  std::set<std::string> seen;
  if (nodes_) collectNames(*nodes_, out, seen);
  return out;
}

}  // namespace gw::prompts
