# models: the clients of vision-language and small language models behind one ModelBackend
# interface (OpenAI-compatible HTTP, Ollama, the offline planner, replay), answer parsing and the
# JSON Schema validator. libcurl does the HTTP; no Qt.
gw_add_stage(models
  SOURCES answer.cpp backend_factory.cpp http_client.cpp json_schema.cpp
          offline_planner.cpp ollama_backend.cpp openai_backend.cpp reply_fields.cpp session.cpp
          stream_parsers.cpp task_parser.cpp
  LINKS gw_core CURL::libcurl Eigen3::Eigen nlohmann_json::nlohmann_json)
