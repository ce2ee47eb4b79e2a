#include "support/chat_fixtures.h"

#include "core/files.h"
#include "core/encoding.h"

namespace gw::test {

std::string tinyPng() {
  return *base64Decode("iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mNkYPhfDwAChwGA60e6kgAAAABJRU5ErkJggg==");
}

nlohmann::json promptSchema(const std::string& file) {
  auto text = readFile(std::string(GW_SOURCE_DIR) + "/prompts/" + file);
  return nlohmann::json::parse(text.value());
}

models::ChatRequest planRequest() {
  models::ChatRequest r;
  r.system = "You plan motions for a robot arm.";
  r.user = "Task: pick up the mug\n- mug at [0.412, 0.120, 0.030]";
  r.images.push_back({"image/png", tinyPng()});
  r.responseSchema = promptSchema("vlm_direct.schema.json");
  r.schemaName = "vlm_direct";
  r.maxTokens = 512;
  return r;
}

std::string validPlanJson() {
  return R"J({"scene_description":{"objects":[{"name":"mug","position":[0.412,0.12,0.03]}]},)J"
         R"J("task_steps":[{"step_id":1,"action":"move_to([0.412, 0.120, 0.130])"},)J"
         R"J({"step_id":2,"action":"grasp('mug')"}]})J";
}

}  // namespace gw::test
