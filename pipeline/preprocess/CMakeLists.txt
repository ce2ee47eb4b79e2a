# preprocess: optional clean-up before segmentation: ground/table removal, voxel sampling, depth
# filtering and cropping, colour histogram equalisation.
gw_add_stage(preprocess
  USES core
  SOURCES preprocess.cpp ground_removal.cpp cloud_export.cpp
  LINKS opencv_core opencv_imgproc pcl_common)
# PCL's filters, segmentation and sample consensus are compiled here from PCL's headers
# (PCL_NO_PRECOMPILE) instead of linked: their libraries cost the headless commands ~0.1 s of
# dynamic loading at every start, for the few templates used (docs/install.md, "Start-up").
target_compile_definitions(gw_preprocess PRIVATE PCL_NO_PRECOMPILE)
# FLANN's k-d tree from its headers calls liblz4 (its index serialization), which Debian's libflann
# brought along: a stage that compiles PCL's k-d tree links it itself (segmentation and plan too).
find_library(GW_LZ4 NAMES lz4 REQUIRED)
target_link_libraries(gw_preprocess PUBLIC ${GW_LZ4})
# The exported cloud's row loops vectorise only when selects between floating-point values may be
# computed on both sides (nothing here reads FP flags or traps on them; the values are the same).
# Its loops are cloned for AVX2 and AVX-512: no multiply-add fused, so each clone gives the
# baseline's values exactly.
set_source_files_properties(cloud_export.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-ffp-contract=off")
