// Answer parsing: finds the JSON object in a model's reply (bare, fenced in markdown, or inside
// prose), bounds its size and nesting, maps known spelling variants onto a schema's field names
// and validates it, so every backend turns raw text into `parsed` the same way.
#pragma once

#include "core/result.h"

#include <nlohmann/json.hpp>

#include <string>

namespace gw::models {

struct AnswerLimits {
  std::size_t maxChars = 1u << 20;  // replies longer than this are not searched
  int maxDepth = 48;                // deeper nesting is refused as hostile or broken
  int maxCandidates = 64;           // '{' positions tried in prose before giving up
};

// The first JSON object found in `raw`: the whole text, else a ```json fence, else a balanced
// {...} inside prose. Reasoning blocks (<think>...</think>) are skipped. Fails with a message
// that says what was wrong (no JSON, nested too deep, too long).
Result<nlohmann::json> extractJsonObject(const std::string& raw, const AnswerLimits& limits = {});

// Rewrites `value` towards `schema` where a model used a known variant: a property spelled with
// other case, spaces or underscores ("Prompt for VLM" -> "PromptForVLM"), a name the schema lists
// in "x-aliases", a number wrapped as {"Value": 0.8} or written as "0.8" or "80%", a boolean flag
// where an integer is expected, a 0/1 flag written as a word ("complete", "done", "incomplete"),
// a point written as {"x":..,"y":..,"z":..} or as one string "[x, y, z]". Strings the schema
// wants as strings (such as actions) are never rewritten.
nlohmann::json normalizeToSchema(nlohmann::json value, const nlohmann::json& schema);

struct AnswerCheck {
  nlohmann::json parsed;  // null when no JSON object was found
  std::string error;      // "" when usable; "unparsable answer: ..." or "schema violation: ..."
};

// Extraction, normalization and validation in one step. With a null schema any JSON object (or
// none, for free text) is accepted. `origin` names the server or backend in messages.
AnswerCheck interpretAnswer(const std::string& raw, const nlohmann::json& schema,
                            const std::string& origin, const AnswerLimits& limits = {});

// A short single-line excerpt of untrusted text for messages (control characters replaced).
std::string excerpt(const std::string& text, std::size_t maxChars = 160);

}  // namespace gw::models
