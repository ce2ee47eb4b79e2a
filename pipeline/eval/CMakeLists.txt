# eval: the paper's evaluation on synthetic work cells: the four metrics (mIoU, ROUGE-L,
# Executability, TSR, the last from the physics stage's simulation of the final plan on the exact
# shapes), cells perceived by the built-in segmenter, ground truth read back from worldgen, personas (simulated planners that
# inject errors, labelled as simulations), and campaigns of tasks x trials x systems with resume,
# shards and merge, the table as Markdown and as a colour-coded PNG (OpenCV draws it). No Qt.
gw_add_stage(eval
  USES core sensors segmentation perception worldgen models plan physics loop robot
  SOURCES metrics.cpp truth.cpp persona.cpp campaign.cpp report.cpp authored_case.cpp overlap_naming.cpp
  LINKS opencv_core opencv_imgproc Eigen3::Eigen nlohmann_json::nlohmann_json)
