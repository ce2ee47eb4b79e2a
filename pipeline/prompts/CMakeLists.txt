# prompts: the prompt template engine, the prompt library (templates and answer schemas found at
# run time in prompts/ or a user's override folder) and the builder that fills them from a perceived scene (plan::Scene) and the verifier's limits.
gw_add_stage(prompts
  USES core models plan
  SOURCES prompt_builder.cpp prompt_library.cpp text_template.cpp
  LINKS Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_definitions(gw_prompts PRIVATE GW_BUILTIN_PROMPTS_DIR="${PROJECT_SOURCE_DIR}/prompts")
