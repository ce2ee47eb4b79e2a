# confidence: the four entropy terms and C = exp(-sum lambda H) for every 3D point of a frame.
gw_add_stage(confidence
  SOURCES terms.cpp confidence_fast.cpp confidence_lidar.cpp confidence_reference.cpp
  LINKS gw_core gw_segmentation opencv_core opencv_imgproc pcl_common pcl_kdtree)
