# projection: LiDAR points projected into the camera image (z-buffer), depth back-projected to
# 3D, lens distortion undone, and the pixel -> 3D point lookups every later stage uses. Depends only on core.
gw_add_stage(projection
  USES core
  SOURCES projection.cpp lookup.cpp overlay.cpp distortion.cpp fusion.cpp
  LINKS opencv_core opencv_imgproc opencv_calib3d Eigen3::Eigen)
