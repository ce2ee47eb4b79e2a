# archive: the SQLite session archive (sessions, iterations, findings, operator decisions, the
# feedback cache) through the SQLite C API, and the supervisor-dataset export.
gw_add_stage(archive
  SOURCES sqlite.cpp schema.cpp archive.cpp feedback_cache.cpp sha256.cpp
  LINKS gw_core gw_plan SQLite::SQLite3 nlohmann_json::nlohmann_json)
