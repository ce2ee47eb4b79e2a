# core: Result, Frame and the small helpers (bounded file reads, JSON <-> Eigen, locale-free numbers, SHA-256,
# base64 and UTF-8) every stage shares.
gw_add_stage(core
  SOURCES encoding.cpp files.cpp json_geometry.cpp json_limits.cpp numbers.cpp sha256.cpp
  LINKS opencv_core Eigen3::Eigen nlohmann_json::nlohmann_json OpenSSL::Crypto)
