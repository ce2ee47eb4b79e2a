# segmentation: object masks, from a label image, COCO JSON, a folder of PNGs, from the built-in tabletop segmenter,
# or from a YOLOv8-seg ONNX network the user brings (OpenCV's DNN module).
find_package(OpenCV 4 REQUIRED COMPONENTS dnn)
gw_add_stage(segmentation
  USES core preprocess
  SOURCES masks.cpp mask_file_segmenter.cpp mask_formats.cpp tabletop_table.cpp tabletop_segmenter.cpp
          euclidean_tabletop_segmenter.cpp kitti_label_segmenter.cpp
          onnx_segmenter.cpp scene_planes.cpp lidar_cluster_segmenter.cpp workspace.cpp
  LINKS nlohmann_json::nlohmann_json opencv_core opencv_imgproc pcl_common)
# PCL's templates from its headers, not its libraries (as in preprocess/CMakeLists.txt).
target_compile_definitions(gw_segmentation PRIVATE PCL_NO_PRECOMPILE)
# The network segmenter compiles on its own: its file-local helpers (a protobuf reader, string
# trimming) keep clear of the other segmenters' and only it needs OpenCV's DNN headers.
set_source_files_properties(onnx_segmenter.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON
                            COMPILE_DEFINITIONS "GW_DNN_MODULE=\"$<TARGET_FILE:gw_dnn>\"")
# OpenCV's dnn (and libprotobuf under it) is loaded by the first network opened, from this module
# (dnn_module.h, core/modules.h): no stage links it.
add_library(gw_dnn MODULE dnn_module.cpp)
target_include_directories(gw_dnn PRIVATE ${PROJECT_SOURCE_DIR}/pipeline)
target_link_libraries(gw_dnn PRIVATE opencv_core opencv_dnn)
target_link_options(gw_dnn PRIVATE -Wl,--as-needed -Wl,-O1)
add_dependencies(gw_segmentation gw_dnn)
