# preprocess: optional clean-up before segmentation: ground/table removal, voxel sampling, depth
# filtering and cropping, colour histogram equalisation.
gw_add_stage(preprocess
  SOURCES preprocess.cpp ground_removal.cpp cloud_export.cpp
  LINKS gw_core opencv_core opencv_imgproc pcl_common pcl_filters pcl_segmentation
        pcl_sample_consensus)
# The exported cloud's row loops vectorise only when selects between floating-point values may be
# computed on both sides (nothing here reads FP flags or traps on them; the values are the same).
# Its loops are cloned for AVX2 and AVX-512: no multiply-add fused, so each clone gives the
# baseline's values exactly.
set_source_files_properties(cloud_export.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-ffp-contract=off")
