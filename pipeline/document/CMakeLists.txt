# document: the workbench's document and its rules, Qt Core only (no widgets, no GUI, no VTK): the
# opened input and its frames, the live input and its hold policy, the perceived scene state, the
# plan draft (the one place that decides whether a plan may be sent), the dialogue log, the
# workbench's session file read with every field checked, the 3D view's geometry, one loop run
# as a job, the execution controller holding the approval authority, and the component statuses.
# widgets/ draws these; the tests drive them without a display.
gw_add_stage(document
  USES core projection sensors segmentation perception models prompts plan loop archive robot transport rosbridge
       recordings foxglove
  SOURCES colour_scale.cpp dialogue_log.cpp execution_controller.cpp input_source.cpp loop_job.cpp scene_watch.cpp
          session_file.cpp
          live_input.cpp outbox.cpp plan_draft.cpp prompt_image.cpp scene_geometry.cpp scene_state.cpp
  LINKS Qt6::Core
        Eigen3::Eigen nlohmann_json::nlohmann_json)
set_target_properties(gw_document PROPERTIES AUTOMOC ON)
