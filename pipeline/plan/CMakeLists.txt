# plan: the plan language, its parser, the symbolic simulation and the deterministic verifier.
gw_add_stage(plan
  USES core sensors task
  SOURCES action.cpp action_syntax.cpp plan.cpp scene.cpp obstacles.cpp finding.cpp goal.cpp
          simulation.cpp format.cpp checks_step.cpp checks_world.cpp constraints.cpp verifier.cpp
          collision.cpp physical.cpp scene_change.cpp
  LINKS pcl_common fcl Eigen3::Eigen nlohmann_json::nlohmann_json)
# PCL's k-d tree from its headers, not its library (as in preprocess/CMakeLists.txt).
target_compile_definitions(gw_plan PRIVATE PCL_NO_PRECOMPILE)
find_library(GW_LZ4 NAMES lz4 REQUIRED)
target_link_libraries(gw_plan PUBLIC ${GW_LZ4})  # FLANN's headers call liblz4 (preprocess/CMakeLists.txt)
