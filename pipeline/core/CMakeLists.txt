# core: Result, Frame and the small helpers (bounded file reads, JSON <-> Eigen, locale-free numbers, SHA-256,
# base64 and UTF-8) every stage shares.
# PNG files are read and written through libpng here (png_codec.h).
find_package(PNG REQUIRED)
gw_add_stage(core
  SOURCES encoding.cpp files.cpp json_geometry.cpp json_limits.cpp numbers.cpp sha256.cpp image_codecs.cpp
          png_codec.cpp image_precheck.cpp modules.cpp
  LINKS opencv_core Eigen3::Eigen nlohmann_json::nlohmann_json OpenSSL::Crypto PNG::PNG)
# OpenCV's imgcodecs (with Debian's GDAL, GDCM, OpenEXR ... chain, 139 libraries) is loaded by the
# first image read or written, from this module (image_codecs.h): no stage links it.
add_library(gw_image_codecs MODULE image_codecs_module.cpp)
target_include_directories(gw_image_codecs PRIVATE ${PROJECT_SOURCE_DIR}/pipeline)
target_link_libraries(gw_image_codecs PRIVATE opencv_core opencv_imgcodecs)
add_dependencies(gw_core gw_image_codecs)
# image_codecs.cpp compiles on its own, not for a name clash: the module's path is a definition
# of that file alone, which a unity batch would not pass to it.
set_source_files_properties(image_codecs.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON
                            COMPILE_DEFINITIONS "GW_IMAGE_CODECS_MODULE=\"$<TARGET_FILE:gw_image_codecs>\"")
