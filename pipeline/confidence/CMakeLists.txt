# confidence: the four entropy terms and C = exp(-sum lambda H) for every 3D point of a frame.
# LiDAR neighbourhoods come from nanoflann (header only, Debian's libnanoflann-dev).
find_path(GW_NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)
gw_add_stage(confidence
  USES core projection segmentation
  SOURCES terms.cpp confidence_fast.cpp confidence_lidar.cpp confidence_reference.cpp
  LINKS opencv_core opencv_imgproc)
target_include_directories(gw_confidence SYSTEM PRIVATE ${GW_NANOFLANN_INCLUDE_DIR})
# The fast path's row loops vectorise only when sqrt need not set errno and selects between
# floating-point values may be computed on both sides (nothing here reads errno or FP flags).
set_source_files_properties(confidence_fast.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
