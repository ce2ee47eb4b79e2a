#include "prompts/prompt_library.h"

#include "core/files.h"
#include "models/json_schema.h"

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#ifndef GW_BUILTIN_PROMPTS_DIR
#define GW_BUILTIN_PROMPTS_DIR "prompts"
#endif

namespace fs = std::filesystem;
using nlohmann::json;

namespace gw::prompts {

namespace {

constexpr std::uint64_t kMaxPromptBytes = 1u << 20;

bool safeFileName(const std::string& name) {
  if (name.empty() || name.size() > 128 || name.front() == '.') return false;
  for (unsigned char c : name)
    if (!(std::isalnum(c) || c == '_' || c == '-' || c == '.')) return false;
  return true;
}

bool isDirectory(const std::string& path) {
  std::error_code ec;
  return !path.empty() && fs::is_directory(path, ec);
}

std::string userConfigFolder() {
  const char* xdg = std::getenv("XDG_CONFIG_HOME");
  if (xdg && *xdg) return (fs::path(xdg) / "groundwork" / "prompts").string();
  const char* home = std::getenv("HOME");
  if (home && *home) return (fs::path(home) / ".config" / "groundwork" / "prompts").string();
  return {};
}

std::string stripFinalNewlines(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

}  // namespace

Result<PromptTemplate> parsePromptTemplate(const std::string& text, const std::string& name, const std::string& path) {
  PromptTemplate t;
  t.name = name;
  t.path = path;
  std::string sections[2];
  int sectionLine[2] = {0, 0};
  int current = -1, lineNo = 0;
  bool inComment = false;  // a {{! ... }} comment before the first section may span lines
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    ++lineNo;
    if (line.rfind("@@", 0) != 0 || inComment) {
      if (current >= 0) {
        sections[current] += line + "\n";
        continue;
      }
      const bool opens = line.rfind("{{!", 0) == 0;
      if (!inComment && !opens && line.find_first_not_of(" \t\r") != std::string::npos)
        return makeError(path + " line " + std::to_string(lineNo) + ": text before '@@ system' or '@@ user'");
      if (opens || inComment) inComment = line.find("}}") == std::string::npos;
      continue;
    }
    std::istringstream words(line.substr(2));
    std::string directive, argument;
    words >> directive >> argument;
    if (directive == "schema" && safeFileName(argument)) {
      t.schemaFile = argument;
    } else if (directive == "system" || directive == "user") {
      current = directive == "system" ? 0 : 1;
      if (sectionLine[current]) return makeError(path + " line " + std::to_string(lineNo) + ": a second '@@ " + directive + "'");
      sectionLine[current] = lineNo + 1;
    } else {
      return makeError(path + " line " + std::to_string(lineNo) + ": unknown directive '" + line +
                       "' (known: '@@ schema FILE', '@@ system', '@@ user')");
    }
  }
  if (!sectionLine[1]) return makeError(path + ": no '@@ user' section");
  for (int i = 0; i < 2; ++i) {
    if (!sectionLine[i]) continue;
    auto parsed = TextTemplate::parse(stripFinalNewlines(sections[i]), path, sectionLine[i]);
    if (!parsed) return Error{parsed.error()};
    (i == 0 ? t.system : t.user) = std::move(parsed.value());
  }
  return t;
}

std::string PromptLibrary::builtinFolder() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "groundwork" / "prompts";
    if (isDirectory(installed.string())) return installed.string();
  }
  return GW_BUILTIN_PROMPTS_DIR;
}

Result<PromptLibrary> PromptLibrary::standard(const std::string& overrideFolder) {
  std::vector<std::string> folders;
  if (!overrideFolder.empty()) {
    if (!isDirectory(overrideFolder)) return makeError(overrideFolder + ": prompt folder does not exist");
    folders.push_back(overrideFolder);
  }
  const char* env = std::getenv("GROUNDWORK_PROMPTS_DIR");
  if (env && *env) {
    if (!isDirectory(env)) return makeError(std::string(env) + " (GROUNDWORK_PROMPTS_DIR): prompt folder does not exist");
    folders.push_back(env);
  }
  const std::string user = userConfigFolder();
  if (isDirectory(user)) folders.push_back(user);
  folders.push_back(builtinFolder());
  return PromptLibrary(std::move(folders));
}

std::string PromptLibrary::locate(const std::string& file) const {
  if (!safeFileName(file)) return {};
  std::error_code ec;
  for (const auto& folder : folders_) {
    const fs::path candidate = fs::path(folder) / file;
    if (fs::is_regular_file(candidate, ec)) return candidate.string();
  }
  return {};
}

Result<PromptTemplate> PromptLibrary::loadTemplate(const std::string& name) const {
  const std::string file = name + ".prompt";
  if (!safeFileName(file)) return makeError("'" + name + "' is not a prompt template name");
  const std::string path = locate(file);
  if (path.empty()) {
    std::string searched;
    for (const auto& f : folders_) searched += (searched.empty() ? "" : ", ") + f;
    return makeError("no prompt template " + file + " in " + searched);
  }
  auto text = readFile(path, kMaxPromptBytes);
  if (!text) return Error{text.error()};
  return parsePromptTemplate(*text, name, path);
}

Result<json> PromptLibrary::loadSchema(const std::string& file) const {
  const std::string path = locate(file);
  if (path.empty()) return makeError("no answer schema " + file + " in the prompt folders");
  auto schema = models::JsonSchema::load(path);
  if (!schema) return Error{schema.error()};
  return schema->document();
}

}  // namespace gw::prompts
