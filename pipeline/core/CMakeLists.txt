# core: Result, Frame and the small helpers (bounded file reads, JSON <-> Eigen) every stage shares.
gw_add_stage(core
  SOURCES files.cpp json_geometry.cpp
  LINKS opencv_core Eigen3::Eigen nlohmann_json::nlohmann_json)
