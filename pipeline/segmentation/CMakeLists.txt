# segmentation: object masks, from a label image or from the built-in tabletop segmenter.
gw_add_stage(segmentation
  SOURCES masks.cpp mask_file_segmenter.cpp tabletop_segmenter.cpp kitti_label_segmenter.cpp
  LINKS gw_core gw_preprocess opencv_core opencv_imgproc opencv_imgcodecs
        pcl_common pcl_kdtree pcl_search pcl_filters pcl_segmentation pcl_sample_consensus)
