# fuzz/: libFuzzer targets for every parser of outside input, one fuzz_<name>.cpp per target.
# Built only with -DGW_FUZZ=ON and clang (scripts/fuzz.sh); sanitizers.cmake gives the libraries
# the same instrumentation. `ninja gw_fuzzers` builds the targets and only the stages they link.
set(GW_FUZZ_TARGETS
  action:gw_plan plan_json:gw_plan settings:gw_plan
  answer:gw_models sse:gw_models ndjson:gw_models
  pcd:gw_sensors ply:gw_sensors kitti_bin:gw_sensors kitti_calib:gw_sensors scene:gw_plan
  ros_messages:gw_transport ros_status:gw_rosbridge foxglove:gw_foxglove
  bag:gw_recordings mcap:gw_recordings message_codecs:gw_recordings json_bounded:gw_core
  intrinsics:gw_sensors trajectory:gw_sensors image_decode:gw_sensors
  coco_masks:gw_segmentation mask_images:gw_segmentation kitti_labels:gw_segmentation
  scene_file:gw_robot task_goal:gw_plan
  completion:gw_models ollama:gw_models http_headers:gw_models session:gw_models
  approval:gw_robot operator_keys:gw_robot urdf:gw_robot sim_faults:gw_robot
  archive:gw_archive feedback_cache:gw_archive eval_files:gw_eval prompt_template:gw_loop
  recording_topics:gw_recordings replan_plan:gw_loop workbench_session:gw_document)
add_custom_target(gw_fuzzers)
foreach(_entry IN LISTS GW_FUZZ_TARGETS)
  string(REPLACE ":" ";" _parts ${_entry})
  list(GET _parts 0 _name)
  list(GET _parts 1 _stage)
  add_executable(fuzz_${_name} fuzz_${_name}.cpp)
  target_link_libraries(fuzz_${_name} PRIVATE ${_stage})
  target_include_directories(fuzz_${_name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(fuzz_${_name} PRIVATE
    GW_FUZZ_SEEDS="${CMAKE_CURRENT_SOURCE_DIR}/seeds" GW_FUZZ_PROMPTS="${PROJECT_SOURCE_DIR}/prompts")
  target_link_options(fuzz_${_name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(gw_fuzzers fuzz_${_name})
endforeach()
