# perception: one frame through every stage (preprocess, segmentation, confidence, markers) and
# the outputs of `groundwork perceive`: annotated.png, confidence.png, scene.json, cloud_base.pcd.
gw_add_stage(perception
  SOURCES perception.cpp scene_json.cpp
  LINKS gw_core gw_projection gw_sensors gw_preprocess gw_segmentation gw_confidence gw_markers
        nlohmann_json::nlohmann_json)
