# segmentation: object masks, from a label image, COCO JSON, a folder of PNGs, or from the built-in tabletop segmenter.
gw_add_stage(segmentation
  SOURCES masks.cpp mask_file_segmenter.cpp mask_formats.cpp tabletop_table.cpp tabletop_segmenter.cpp
          euclidean_tabletop_segmenter.cpp kitti_label_segmenter.cpp
          scene_planes.cpp lidar_cluster_segmenter.cpp workspace.cpp
  LINKS gw_core gw_preprocess nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs
        pcl_common pcl_kdtree pcl_search pcl_filters pcl_segmentation pcl_sample_consensus)
