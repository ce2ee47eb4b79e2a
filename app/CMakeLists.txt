# app/: the `groundwork` executable. main.cpp only dispatches; each subcommand lives in commands/.
# window/ composes the workbench's main window from the widgets library.
file(GLOB _command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
file(GLOB _window_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/window/*.cpp)
add_executable(groundwork main.cpp ${_command_sources} ${_window_sources})
target_include_directories(groundwork PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(groundwork PRIVATE gw::pipeline gw::widgets Qt6::Core)
# Unity build: the ask, plan and eval commands each define opt(), number(), addOptions() or
# modelOptions() in an anonymous namespace, as cli.cpp does; each compiles on its own.
gw_unity_build(groundwork)
set_source_files_properties(commands/ask_command.cpp commands/plan_command.cpp
                            commands/eval_command.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

# bench/: the peer pipelines and timing of `groundwork bench`, linked only by the executable.
# Open3D is a bench-only dependency: without it the build works and the Open3D peer is skipped.
add_library(gw_bench STATIC bench/timing.cpp bench/pcl_peer.cpp)
target_include_directories(gw_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gw_bench PUBLIC gw::pipeline)
find_package(Open3D QUIET)
find_package(OpenMP QUIET COMPONENTS CXX)
if(Open3D_FOUND AND OpenMP_CXX_FOUND)
  target_sources(gw_bench PRIVATE bench/open3d_peer.cpp)
  target_link_libraries(gw_bench PRIVATE Open3D::Open3D OpenMP::OpenMP_CXX)
  target_compile_definitions(gw_bench PUBLIC GW_HAVE_OPEN3D=1)
  message(STATUS "groundwork bench: Open3D ${Open3D_VERSION} peer enabled")
else()
  message(STATUS "groundwork bench: Open3D not found, the Open3D peer is skipped")
endif()
target_link_libraries(groundwork PRIVATE gw_bench)
