# confidence: the four entropy terms and C = exp(-sum lambda H) for every 3D point of a frame.
gw_add_stage(confidence
  SOURCES terms.cpp confidence_fast.cpp confidence_lidar.cpp confidence_reference.cpp
  LINKS gw_core gw_segmentation opencv_core opencv_imgproc pcl_common pcl_kdtree)
# The fast path's row loops vectorise only when sqrt need not set errno and selects between
# floating-point values may be computed on both sides (nothing here reads errno or FP flags).
set_source_files_properties(confidence_fast.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
