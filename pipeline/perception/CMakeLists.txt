# perception: one frame through every stage (preprocess, segmentation, confidence, markers) and
# the outputs of `groundwork perceive`: annotated.png, confidence.png, scene.json, cloud_base.pcd.
gw_add_stage(perception
  USES core projection sensors preprocess segmentation confidence markers
  SOURCES perception.cpp scene_json.cpp
  LINKS nlohmann_json::nlohmann_json)
