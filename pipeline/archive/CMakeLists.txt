# archive: the SQLite session archive (sessions, iterations, findings, operator decisions, the
# feedback cache) through the SQLite C API, the loop's recorder on top of it, and the export of
# supervisor training data.
gw_add_stage(archive
  USES core plan loop
  SOURCES sqlite.cpp schema.cpp archive.cpp feedback_cache.cpp recorder.cpp
          augment.cpp slm_dataset.cpp
  LINKS SQLite::SQLite3 OpenSSL::Crypto nlohmann_json::nlohmann_json)
