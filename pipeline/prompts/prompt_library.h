// PromptLibrary: finds the prompt templates and answer schemas (prompts/*.prompt, *.schema.json)
// at run time, in a user's override folder first, so an operator edits a prompt without rebuilding.
#pragma once

#include "core/result.h"
#include "prompts/text_template.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace gw::prompts {

// A template file: directive lines "@@ schema FILE", "@@ system" and "@@ user" split it into the
// system prompt, the user prompt, and the schema the answer must match (prompts/README.md).
struct PromptTemplate {
  std::string name;        // "direct"
  std::string path;        // the file it was read from
  std::string schemaFile;  // "vlm_direct.schema.json"; empty for free-text answers
  TextTemplate system, user;
};

Result<PromptTemplate> parsePromptTemplate(const std::string& text, const std::string& name, const std::string& path);

class PromptLibrary {
 public:
  // Folders searched in order; the first that holds a file wins.
  explicit PromptLibrary(std::vector<std::string> folders) : folders_(std::move(folders)) {}

  // The usual search path: `overrideFolder` (when given; it must exist), $GROUNDWORK_PROMPTS_DIR,
  // $XDG_CONFIG_HOME/groundwork/prompts (or ~/.config/groundwork/prompts), then the built-in one.
  static Result<PromptLibrary> standard(const std::string& overrideFolder = "");
  // share/groundwork/prompts beside the executable when installed, else the source tree's prompts/.
  static std::string builtinFolder();

  // The path of `file` in the first folder that has it; "" when none does.
  std::string locate(const std::string& file) const;
  Result<PromptTemplate> loadTemplate(const std::string& name) const;  // "direct" -> direct.prompt
  Result<nlohmann::json> loadSchema(const std::string& file) const;
  const std::vector<std::string>& folders() const { return folders_; }

 private:
  std::vector<std::string> folders_;
};

}  // namespace gw::prompts
