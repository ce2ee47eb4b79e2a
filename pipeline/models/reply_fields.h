// Typed reads of fields in an untrusted model-server reply. A field that is absent or null reads
// as absent; a field of another type is a problem that names the field by its path
// ("choices[0].message.content is a number, not a string"), kept for the caller to report. No
// read throws, whatever the reply holds.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

namespace gw::models {

class ReplyFields {
 public:
  // The object of a whole reply (or one streamed chunk); `prefix` starts every field path.
  explicit ReplyFields(std::string prefix = {}) : prefix_(std::move(prefix)) {}

  // Each returns nullopt / nullptr when the key is absent or null, or when its value has the
  // wrong type (then the first such problem is kept).
  const nlohmann::json* object(const nlohmann::json& parent, const std::string& key, const std::string& path);
  const nlohmann::json* array(const nlohmann::json& parent, const std::string& key, const std::string& path);
  std::optional<std::string> text(const nlohmann::json& parent, const std::string& key, const std::string& path);
  // A token count: a non-negative integer that fits an int (a float with no fraction is taken).
  std::optional<int> count(const nlohmann::json& parent, const std::string& key, const std::string& path);
  std::optional<bool> flag(const nlohmann::json& parent, const std::string& key, const std::string& path);

  // Notes a problem with a field that is present but unusable.
  void wrongType(const std::string& path, const nlohmann::json& value, const char* expected);

  bool ok() const { return problem_.empty(); }
  const std::string& problem() const { return problem_; }

 private:
  const nlohmann::json* present(const nlohmann::json& parent, const std::string& key) const;
  std::string pathOf(const std::string& path) const { return prefix_.empty() ? path : prefix_ + "." + path; }

  std::string prefix_;
  std::string problem_;
};

// "a number", "a string", "an object", "null", ... for messages about a wrong type.
std::string jsonKindPhrase(const nlohmann::json& value);

}  // namespace gw::models
