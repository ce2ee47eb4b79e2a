# models: the clients of vision-language and small language models behind one ModelBackend
# interface (OpenAI-compatible HTTP, Ollama, the offline planner, replay), answer parsing and the
# JSON Schema validator. libcurl does the HTTP; no Qt.
gw_add_stage(models
  USES core task
  SOURCES answer.cpp backend_factory.cpp http_client.cpp json_schema.cpp
          offline_planner.cpp ollama_backend.cpp openai_backend.cpp reply_fields.cpp session.cpp
          stream_parsers.cpp
  LINKS Eigen3::Eigen nlohmann_json::nlohmann_json)
# libcurl (with GnuTLS, Kerberos, LDAP, libssh2 ... under it) is loaded by the first request, from
# this module (curl_module.h, core/modules.h): the stage uses its headers only.
add_library(gw_curl MODULE curl_module.cpp)
target_include_directories(gw_curl PRIVATE ${PROJECT_SOURCE_DIR}/pipeline)
target_link_libraries(gw_curl PRIVATE CURL::libcurl)
target_link_options(gw_curl PRIVATE -Wl,--as-needed -Wl,-O1)
add_dependencies(gw_models gw_curl)
target_include_directories(gw_models PRIVATE $<TARGET_PROPERTY:CURL::libcurl,INTERFACE_INCLUDE_DIRECTORIES>)
set_source_files_properties(http_client.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON
                            COMPILE_DEFINITIONS "GW_CURL_MODULE=\"$<TARGET_FILE:gw_curl>\"")
