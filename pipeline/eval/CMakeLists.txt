# eval: the paper's evaluation on synthetic work cells: the four metrics (mIoU, ROUGE-L,
# Executability, TSR, the last from the physics stage's simulation of the final plan on the exact
# shapes), cells perceived by the built-in segmenter, ground truth read back from worldgen, personas (simulated planners that
# inject errors, labelled as simulations), and campaigns of tasks x trials x systems with resume,
# shards and merge, the table as Markdown and as a colour-coded PNG (OpenCV draws it). No Qt.
gw_add_stage(eval
  SOURCES metrics.cpp truth.cpp persona.cpp campaign.cpp report.cpp authored_case.cpp overlap_naming.cpp
  LINKS gw_core gw_sensors gw_segmentation gw_perception gw_worldgen gw_models gw_plan gw_physics gw_loop
        gw_robot opencv_core opencv_imgproc Eigen3::Eigen nlohmann_json::nlohmann_json)
