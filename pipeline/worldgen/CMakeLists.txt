# worldgen: synthetic work cells with exact ground truth. Analytic shapes (a table, a headphone, a
# headphone stand, distractors, a hand) posed from a seed, a CPU ray caster giving RGB, depth and
# instance labels (optionally with Kinect-like noise, or a spinning LiDAR scan), written as an
# ordinary scene input plus truth.json; a ChArUco board traced into the view at an exactly known
# pose for the calibration tests. OpenCV only encodes the PNG files and draws the board; no Qt.
gw_add_stage(worldgen
  USES core calibration
  SOURCES shapes.cpp cell.cpp render.cpp writer.cpp board_scene.cpp
  LINKS opencv_core Eigen3::Eigen nlohmann_json::nlohmann_json)
