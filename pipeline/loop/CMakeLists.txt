# loop: the supervisor (verifier findings plus an optional SLM) and the paper's Algorithm 2 with
# single-dimension adjustments, feedback history, fallback and hand-over to the operator.
# Collaborators (model backends, prompt builders, the archive) come in through interfaces.
gw_add_stage(loop
  SOURCES feedback.cpp supervisor.cpp roi.cpp ranking.cpp loop.cpp session_json.cpp
  LINKS gw_core gw_plan nlohmann_json::nlohmann_json)
