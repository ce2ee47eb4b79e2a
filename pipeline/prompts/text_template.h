// TextTemplate: the small logic-less template language of the prompt files (a subset of
// Mustache), so an operator can edit a prompt's wording without touching code.
#pragma once

#include "core/result.h"

#include <nlohmann/json.hpp>

#include <memory>
#include <string>
#include <vector>

namespace gw::prompts {

// Syntax:
//   {{name}}, {{a.b}}   the value (strings as they are, numbers, lists as compact JSON);
//                       a name with no value is an error, so a typo cannot go unnoticed
//   {{.}}               the current list element
//   {{#name}}...{{/name}}  repeated for each element of a list, once for any other value that
//                       is not false, null, "" or []; skipped otherwise (a missing name too)
//   {{^name}}...{{/name}}  shown only when name is missing, false, null, "" or []
//   {{! comment }}
// A line that holds only a section tag or a comment disappears from the output entirely.
class TextTemplate {
 public:
  // `origin` and `firstLine` place errors: "prompts/direct.prompt line 14: ...".
  static Result<TextTemplate> parse(const std::string& text, const std::string& origin, int firstLine = 1);
  Result<std::string> render(const nlohmann::json& context) const;
  // Every name the template refers to, in order of first use.
  std::vector<std::string> names() const;

  struct Node;

 private:
  std::shared_ptr<const std::vector<Node>> nodes_;  // immutable once parsed: copies share it
  std::string origin_;
};

}  // namespace gw::prompts
