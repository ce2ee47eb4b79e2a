// The syntax layer of the plan language: text -> one call with positional and named arguments.
// Knows nothing about which functions exist; action.cpp binds calls to actions.
#pragma once

#include "plan/action.h"

#include <string>
#include <vector>

namespace gw::plan::syntax {

// Units a number may carry; values are stored converted to metres, newtons, degrees, m/s.
enum class Unit { None, Length, Force, Angle, Speed };

struct Value {
  enum class Type { Number, String, Name, List };
  Type type = Type::Number;
  double number = 0;
  Unit unit = Unit::None;
  std::string unitText;  // as written, for messages
  std::string text;      // String and Name
  std::vector<Value> items;
  int column = 1;
};

struct Argument {
  std::string name;  // empty for a positional argument
  int column = 1;
  Value value;
};

struct Call {
  std::string function;
  int column = 1;
  std::vector<Argument> args;
};

struct SyntaxResult {
  std::optional<Call> call;
  ParseError error;
};

constexpr int kMaxNesting = 4;
constexpr std::size_t kMaxArguments = 16;
constexpr std::size_t kMaxListItems = 16;

SyntaxResult parseCall(const std::string& text);

const char* valueTypeName(Value::Type type);

}  // namespace gw::plan::syntax
