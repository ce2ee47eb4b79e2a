// Model answer extraction: JSON found in bare text, ```json fences, prose or <think> blocks, cut
// off mid-object, then normalised and validated against the project's answer schemas.
#include "models/answer.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

std::vector<nlohmann::json> loadAnswerSchemas() {
  std::vector<nlohmann::json> schemas{nlohmann::json()};  // null: any object, or free text
  for (const char* name : {"vlm_direct", "vlm_iterative", "supervisor"}) {
    std::ifstream in(std::string(GW_FUZZ_PROMPTS) + "/" + name + ".schema.json");
    std::stringstream text;
    text << in.rdbuf();
    auto schema = nlohmann::json::parse(text.str(), nullptr, false);
    if (schema.is_discarded()) __builtin_trap();  // the harness cannot find prompts/
    schemas.push_back(std::move(schema));
  }
  return schemas;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::vector<nlohmann::json> schemas = loadAnswerSchemas();
  if (size == 0) return 0;
  // The first byte picks the schema and small limits, so the limits' edges are reached too.
  const std::uint8_t pick = data[0];
  const std::string raw(reinterpret_cast<const char*>(data + 1), size - 1);
  gw::models::AnswerLimits limits;
  if (pick & 0x10) {
    limits.maxChars = 256;
    limits.maxDepth = 3;
    limits.maxCandidates = 2;
  }
  (void)gw::models::excerpt(raw, pick & 0x20 ? 7 : 160);
  const auto extracted = gw::models::extractJsonObject(raw, limits);
  const auto& schema = schemas[pick % schemas.size()];
  if (extracted && !schema.is_null()) (void)gw::models::normalizeToSchema(*extracted, schema);
  const gw::models::AnswerCheck check = gw::models::interpretAnswer(raw, schema, "fuzz", limits);
  if (check.error.empty() && !schema.is_null() && check.parsed.is_null()) __builtin_trap();
  return 0;
}
