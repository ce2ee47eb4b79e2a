// Prompt template folders (--prompts DIR, an operator's override of prompts/): the first byte
// picks which file of the folder the rest of the input is (a .prompt template or an answer
// schema), the other files are the built-in ones behind it in the search path; then the folder
// goes through loop::templateVlmPrompt and templateSupervisorRenderer (what plan and the
// workbench call with --prompts), and the template is parsed and rendered into the request of the
// strategy (or the supervisor) that file belongs to (prompts::buildVlmRequest /
// buildSupervisorRequest, which parse the directives, fill the text template and load the schema).
#include "fuzz_support.h"
#include "loop/template_prompts.h"
#include "plan/scene.h"
#include "plan/verifier.h"
#include "prompts/prompt_builder.h"
#include "prompts/prompt_library.h"

#include <filesystem>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const char* files[] = {"direct.prompt", "iterative.prompt", "cot.prompt", "supervisor.prompt",
                                "vlm_direct.schema.json", "vlm_iterative.schema.json", "supervisor.schema.json",
                                "vlm_cot.schema.json"};
  static const std::string folder = [] {
    const std::string dir = gw::fuzz::scratchPath("prompts");
    std::filesystem::create_directories(dir);
    return dir;
  }();
  static const gw::plan::Scene scene = [] {
    gw::plan::Scene s;
    gw::plan::SceneObject mug;
    mug.name = "mug";
    mug.label = 1;
    mug.marker = {0.4, 0.1, 0.05};
    s.objects.push_back(mug);
    return s;
  }();
  // The strategy each file belongs to (files[k]'s template or schema).
  static const char* users[] = {"direct", "iterative", "cot", "supervisor", "direct", "iterative", "supervisor", "cot"};
  static std::string last;
  gw::fuzz::Bytes in(data, size);
  const int pick = in.byte() % 8;
  const std::string file = folder + "/" + files[pick];
  if (!last.empty() && last != file) std::filesystem::remove(last);
  last = file;
  gw::fuzz::writeText(file, in.rest());

  const gw::plan::VerifierSettings limits;
  (void)gw::loop::templateVlmPrompt(folder, limits);
  (void)gw::loop::templateSupervisorRenderer(folder, limits);
  const gw::prompts::PromptLibrary library({folder, std::string(GW_FUZZ_PROMPTS)});
  const std::string user = users[pick];
  if (user != "supervisor") {
    gw::prompts::VlmPromptInputs v;
    v.strategy = user;
    v.task = "put the mug on the box";
    v.scene = &scene;
    v.history.push_back({1, R"({"task_steps": []})", "the mug is not on the box", 0.4});
    v.feedback = "try again";
    v.iteration = 2;
    (void)gw::prompts::buildVlmRequest(library, v);
    return 0;
  }
  gw::prompts::SupervisorPromptInputs s;
  s.task = "put the mug on the box";
  s.vlmOutput = nlohmann::json::parse(R"j({"task_steps": [{"step_id": 1, "action": "open_gripper()"}]})j");
  s.scene = &scene;
  s.feedbackHistory = {"too close to the bowl"};
  (void)gw::prompts::buildSupervisorRequest(library, s);
  return 0;
}
