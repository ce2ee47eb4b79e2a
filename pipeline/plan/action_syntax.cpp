#include "plan/action_syntax.h"
#include "core/numbers.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace gw::plan::syntax {

namespace {

struct UnitSpelling {
  const char* text;
  Unit unit;
  double scale;
};

// Longest spellings first so that "mm/s" wins over "mm" and "m".
const UnitSpelling kUnits[] = {
    {"degrees", Unit::Angle, 1.0},  {"newtons", Unit::Force, 1.0}, {"newton", Unit::Force, 1.0},
    {"mm/s", Unit::Speed, 0.001},   {"cm/s", Unit::Speed, 0.01},   {"m/s", Unit::Speed, 1.0},
    {"deg", Unit::Angle, 1.0},      {"rad", Unit::Angle, 57.29577951308232},
    {"\xC2\xB0", Unit::Angle, 1.0},  // the degree sign in UTF-8
    {"mm", Unit::Length, 0.001},    {"cm", Unit::Length, 0.01},    {"m", Unit::Length, 1.0},
    {"N", Unit::Force, 1.0},
};

bool isIdentStart(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool isIdentChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.';
}

// Typographic quotes the models like to write: ‘ ’ “ ” (3 bytes each in UTF-8).
int quoteLength(const std::string& s, std::size_t i) {
  if (s[i] == '\'' || s[i] == '"') return 1;
  if (i + 2 < s.size() && static_cast<unsigned char>(s[i]) == 0xE2 &&
      static_cast<unsigned char>(s[i + 1]) == 0x80) {
    const auto c = static_cast<unsigned char>(s[i + 2]);
    if (c == 0x98 || c == 0x99 || c == 0x9C || c == 0x9D) return 3;
  }
  return 0;
}

class Parser {
 public:
  explicit Parser(const std::string& text) : s_(text) {}

  SyntaxResult run() {
    SyntaxResult result;
    Call call;
    if (!parseTop(call)) {
      result.error = error_;
      return result;
    }
    result.call = std::move(call);
    return result;
  }

 private:
  const std::string& s_;
  std::size_t i_ = 0;
  ParseError error_;

  int column() const { return static_cast<int>(i_) + 1; }
  bool atEnd() const { return i_ >= s_.size(); }
  char peek() const { return atEnd() ? '\0' : s_[i_]; }

  bool fail(const std::string& message, int col = 0) {
    error_ = ParseError{"syntax", col > 0 ? col : column(), message};
    return false;
  }
  void skipSpace() {
    while (!atEnd() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  std::string describeHere() const {
    if (atEnd()) return "the end of the text";
    return std::string("'") + s_[i_] + "'";
  }

  bool parseTop(Call& call) {
    skipSpace();
    if (atEnd()) return fail("the action is empty");
    if (!isIdentStart(peek())) return fail("expected a function name, found " + describeHere());
    call.column = column();
    call.function = identifier();
    skipSpace();
    if (peek() != '(')
      return fail("expected '(' after '" + call.function + "', found " + describeHere() +
                  ": an action is one call such as move_to([x, y, z])");
    ++i_;
    if (!parseArguments(call)) return false;
    skipSpace();
    if (peek() == ';') ++i_;
    skipSpace();
    if (s_.compare(i_, 1, "#") == 0 || s_.compare(i_, 2, "//") == 0) i_ = s_.size();
    if (!atEnd()) return fail("unexpected text after the call: one action per step");
    return true;
  }

  std::string identifier() {
    const std::size_t start = i_;
    while (!atEnd() && isIdentChar(s_[i_])) ++i_;
    return s_.substr(start, i_ - start);
  }

  bool parseArguments(Call& call) {
    skipSpace();
    if (peek() == ')') {
      ++i_;
      return true;
    }
    for (;;) {
      if (call.args.size() >= kMaxArguments) return fail("too many arguments");
      Argument arg;
      if (!parseArgument(arg)) return false;
      call.args.push_back(std::move(arg));
      skipSpace();
      if (peek() == ',') {
        ++i_;
        skipSpace();
        if (peek() == ')') {  // a trailing comma
          ++i_;
          return true;
        }
        continue;
      }
      if (peek() == ')') {
        ++i_;
        return true;
      }
      return fail("expected ',' or ')' in the argument list, found " + describeHere());
    }
  }

  bool parseArgument(Argument& arg) {
    skipSpace();
    arg.column = column();
    if (isIdentStart(peek())) {
      const std::size_t save = i_;
      std::string name = identifier();
      skipSpace();
      if (peek() == '=' || peek() == ':') {
        ++i_;
        arg.name = std::move(name);
        return parseValue(arg.value, 0);
      }
      i_ = save;
    }
    return parseValue(arg.value, 0);
  }

  bool parseValue(Value& v, int depth) {
    skipSpace();
    v.column = column();
    const char c = peek();
    if (c == '[' || c == '(') return parseList(v, depth, c == '[' ? ']' : ')');
    if (quoteLength(s_, i_) > 0) return parseString(v);
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.')
      return parseNumber(v);
    if (isIdentStart(c)) {
      v.type = Value::Type::Name;
      v.text = identifier();
      return true;
    }
    return fail("expected a value, found " + describeHere());
  }

  bool parseList(Value& v, int depth, char close) {
    if (depth >= kMaxNesting) return fail("lists are nested too deeply");
    v.type = Value::Type::List;
    ++i_;
    skipSpace();
    if (peek() == close) {
      ++i_;
      return true;
    }
    for (;;) {
      if (v.items.size() >= kMaxListItems) return fail("the list has too many items");
      Value item;
      if (!parseValue(item, depth + 1)) return false;
      v.items.push_back(std::move(item));
      skipSpace();
      if (peek() == ',') {
        ++i_;
        skipSpace();
        if (peek() == close) {
          ++i_;
          return true;
        }
        continue;
      }
      if (peek() == close) {
        ++i_;
        return true;
      }
      return fail(std::string("expected ',' or '") + close + "' in the list, found " +
                  describeHere());
    }
  }

  bool parseString(Value& v) {
    const int open = column();
    i_ += static_cast<std::size_t>(quoteLength(s_, i_));
    const std::size_t start = i_;
    while (!atEnd() && quoteLength(s_, i_) == 0) ++i_;
    if (atEnd()) return fail("the string is not closed", open);
    v.type = Value::Type::String;
    v.text = s_.substr(start, i_ - start);
    i_ += static_cast<std::size_t>(quoteLength(s_, i_));
    return true;
  }

  bool parseNumber(Value& v) {
    const std::size_t start = i_;
    if (peek() == '-' || peek() == '+') ++i_;
    bool digits = false;
    while (std::isdigit(static_cast<unsigned char>(peek()))) ++i_, digits = true;
    if (peek() == '.') {
      ++i_;
      while (std::isdigit(static_cast<unsigned char>(peek()))) ++i_, digits = true;
    }
    if (!digits) return fail("expected a number", static_cast<int>(start) + 1);
    if (peek() == 'e' || peek() == 'E') {
      std::size_t j = i_ + 1;
      if (j < s_.size() && (s_[j] == '-' || s_[j] == '+')) ++j;
      if (j < s_.size() && std::isdigit(static_cast<unsigned char>(s_[j]))) {
        i_ = j;
        while (std::isdigit(static_cast<unsigned char>(peek()))) ++i_;
      }
    }
    const std::string literal = s_.substr(start, i_ - start);
    v.type = Value::Type::Number;
    // from_chars, not strtod: under a comma locale strtod stops at the '.' and "0.45" would read
    // as 0 while the operator approves "0.45".
    const auto number = parseDouble(literal);
    if (!number) return fail("the number is out of range", static_cast<int>(start) + 1);
    v.number = *number;
    if (!std::isfinite(v.number)) return fail("the number is out of range", static_cast<int>(start) + 1);
    parseUnit(v);
    return true;
  }

  void parseUnit(Value& v) {
    std::size_t j = i_;
    while (j < s_.size() && s_[j] == ' ') ++j;
    for (const auto& u : kUnits) {
      const std::size_t n = std::strlen(u.text);
      if (s_.compare(j, n, u.text) != 0) continue;
      if (j + n < s_.size() && isIdentChar(s_[j + n]) && s_[j + n] != '.') continue;
      v.unit = u.unit;
      v.unitText = u.text;
      v.number *= u.scale;
      i_ = j + n;
      return;
    }
  }
};

}  // namespace

SyntaxResult parseCall(const std::string& text) { return Parser(text).run(); }

const char* valueTypeName(Value::Type type) {
  switch (type) {
    case Value::Type::Number: return "a number";
    case Value::Type::String: return "a string";
    case Value::Type::Name: return "a name";
    case Value::Type::List: return "a list";
  }
  return "a value";
}

}  // namespace gw::plan::syntax
