# loop: the supervisor (verifier findings plus an optional SLM) and the paper's Algorithm 2 with
# single-dimension adjustments, feedback history, fallback and hand-over to the operator.
# Collaborators (model backends, prompt builders, the archive) come in through interfaces;
# template_prompts.cpp is the one adapter that fills them from the prompts stage's templates.
gw_add_stage(loop
  USES core models plan prompts
  SOURCES feedback.cpp supervisor.cpp roi.cpp ranking.cpp loop.cpp session_json.cpp
          template_prompts.cpp redact.cpp replan.cpp executed_prefix.cpp
  LINKS nlohmann_json::nlohmann_json)
