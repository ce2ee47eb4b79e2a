// Requests and answers shared by the backend tests: a tiny real PNG, the prompts/ schemas, and a
// plan answer that satisfies them.
#pragma once

#include "models/backend.h"

#include <string>

namespace gw::test {

std::string tinyPng();  // a valid 1x1 PNG file
nlohmann::json promptSchema(const std::string& file);  // prompts/<file>, parsed
// A request with a system and user text, the tiny PNG, and prompts/vlm_direct.schema.json.
models::ChatRequest planRequest();
// A plan that satisfies vlm_direct.schema.json, as compact JSON text.
std::string validPlanJson();

}  // namespace gw::test
