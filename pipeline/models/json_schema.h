// JsonSchema: checks JSON values against the JSON Schema subset that the model-output schemas in
// prompts/ and the OpenAPI chat-completions request schema use, with messages that name the path.
#pragma once

#include "core/result.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace gw::models {

// Keywords understood: $ref (local "#/..." pointers), type (a name or a list), nullable (OpenAPI),
// enum, const, properties, required, additionalProperties, items, minItems, maxItems, minLength,
// maxLength, minimum, maximum, exclusiveMinimum, exclusiveMaximum, allOf, anyOf, oneOf, not.
// Annotations (description, title, default, format, discriminator, x-*) are ignored.
class JsonSchema {
 public:
  // `origin` names the schema in messages (a file name, "CreateChatCompletionRequest").
  static Result<JsonSchema> fromJson(nlohmann::json schema, std::string origin);
  static Result<JsonSchema> load(const std::string& path);

  // Each problem reads "at /task_steps/2/action: expected string, got number"; at most
  // `maxProblems` are returned. Empty when the value conforms.
  std::vector<std::string> validate(const nlohmann::json& value, std::size_t maxProblems = 20) const;
  bool accepts(const nlohmann::json& value) const { return validate(value, 1).empty(); }

  const nlohmann::json& document() const { return schema_; }
  const std::string& origin() const { return origin_; }

 private:
  JsonSchema(nlohmann::json schema, std::string origin)
      : schema_(std::move(schema)), origin_(std::move(origin)) {}
  nlohmann::json schema_;
  std::string origin_;
};

// The schema as sent to servers for structured output: without the keys only Groundwork reads
// ("x-aliases" and other "x-" keys) and without "$schema".
nlohmann::json schemaForServer(const nlohmann::json& schema);

// Follows a local "$ref" ("#/$defs/Name", "#/definitions/Name"); null when it does not resolve.
const nlohmann::json* resolveSchemaRef(const nlohmann::json& root, const std::string& ref);

// A short description of a JSON value's type for messages: "string", "integer", "null", ...
std::string jsonTypeName(const nlohmann::json& value);

// `key` escaped as one token of a JSON pointer (RFC 6901: "~" as "~0", "/" as "~1").
std::string jsonPointerToken(const std::string& key);

}  // namespace gw::models
