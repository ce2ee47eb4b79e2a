# segmentation: object masks, from a label image, COCO JSON, a folder of PNGs, from the built-in tabletop segmenter,
# or from a YOLOv8-seg ONNX network the user brings (OpenCV's DNN module).
find_package(OpenCV 4 REQUIRED COMPONENTS dnn)
gw_add_stage(segmentation
  SOURCES masks.cpp mask_file_segmenter.cpp mask_formats.cpp tabletop_table.cpp tabletop_segmenter.cpp
          euclidean_tabletop_segmenter.cpp kitti_label_segmenter.cpp
          onnx_segmenter.cpp scene_planes.cpp lidar_cluster_segmenter.cpp workspace.cpp
  LINKS gw_core gw_preprocess nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_dnn
        pcl_common)
# PCL's templates from its headers, not its libraries (as in preprocess/CMakeLists.txt).
target_compile_definitions(gw_segmentation PRIVATE PCL_NO_PRECOMPILE)
