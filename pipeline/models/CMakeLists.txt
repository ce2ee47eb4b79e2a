# models: the clients of vision-language and small language models behind one ModelBackend
# interface (OpenAI-compatible HTTP, Ollama, the offline planner, replay), answer parsing and the
# JSON Schema validator. libcurl does the HTTP; no Qt.
gw_add_stage(models
  USES core task
  SOURCES answer.cpp backend_factory.cpp http_client.cpp json_schema.cpp
          offline_planner.cpp ollama_backend.cpp openai_backend.cpp reply_fields.cpp session.cpp
          stream_parsers.cpp
  LINKS CURL::libcurl Eigen3::Eigen nlohmann_json::nlohmann_json)
# Unity build: session.cpp defines pointerToken() in an anonymous namespace as json_schema.cpp does.
set_source_files_properties(session.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
