# app/: four executables (docs/install.md, "The executables"; docs/architecture.md, "Start-up"):
#   groundwork              the front: links only the C library; prints --help itself and hands
#                           every other command line to groundwork-headless beside it
#   groundwork-headless     every headless command and the dispatcher; links the pipeline and Qt Core
#                           only (no QtWidgets, no VTK, no Open3D)
#   groundwork-gui          gui, screenshot, bench view and bench live (the widgets library, VTK)
#   groundwork-bench-peers  bench perceive --peers (PCL's and Open3D's peer pipelines)
# groundwork-headless hands a command to the last two by exec'ing them from its own folder with the
# same arguments (commands/locations.h). Each subcommand lives in commands/; window/ composes the
# workbench's main window from the widgets library.
set(_gui_commands gui_command screenshot_command window_options bench_view bench_live)
file(GLOB _command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
set(_headless_sources "")
set(_gui_sources "")
foreach(_src IN LISTS _command_sources)
  get_filename_component(_stem ${_src} NAME_WE)
  if(_stem IN_LIST _gui_commands)
    list(APPEND _gui_sources ${_src})
  elseif(NOT _stem MATCHES "^(cli|options|plan_inputs|backend_options|approval_inputs|locations)$")
    list(APPEND _headless_sources ${_src})
  endif()
endforeach()
file(GLOB _window_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/window/*.cpp)

# What every executable shares: the option and input helpers and where things are found.
add_library(gw_cli STATIC commands/cli.cpp commands/options.cpp commands/plan_inputs.cpp commands/backend_options.cpp
                          commands/approval_inputs.cpp commands/locations.cpp)
target_include_directories(gw_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gw_cli PUBLIC gw::pipeline Qt6::Core)
# The data beside the source tree (../shared), for a groundwork run from its build folder.
target_compile_definitions(gw_cli PRIVATE GW_SOURCE_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")

# bench/: the timing helpers of `groundwork bench`, and the peer pipelines of
# groundwork-bench-peers. Open3D is a bench-only dependency: without it the build works and the
# Open3D peer is skipped.
add_library(gw_bench STATIC bench/timing.cpp bench/centroids.cpp)
target_include_directories(gw_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gw_bench PUBLIC gw::pipeline)

add_executable(groundwork-headless main.cpp ${_headless_sources})
target_link_libraries(groundwork-headless PRIVATE gw_cli gw_bench gw::pipeline Qt6::Core)
gw_unity_build(groundwork-headless)

# window/: the workbench's main window, a library of its own so that the GUI tests that compose the
# real window (tests/CMakeLists.txt) link the very code the executable links, compiled once.
add_library(gw_window STATIC ${_window_sources})
target_include_directories(gw_window PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gw_window PUBLIC gw::pipeline gw::widgets Qt6::Core)

add_executable(groundwork-gui gui_main.cpp ${_gui_sources})
target_include_directories(groundwork-gui PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(groundwork-gui PRIVATE gw_cli gw_bench gw_window gw::pipeline gw::widgets Qt6::Core)
gw_unity_build(groundwork-gui)

add_executable(groundwork-bench-peers bench_peers_main.cpp commands/bench_perceive.cpp bench/pcl_peer.cpp)
# The PCL peer is PCL as its users link it: the precompiled filters, segmentation and search.
target_link_libraries(groundwork-bench-peers PRIVATE gw_cli gw_bench gw::pipeline Qt6::Core pcl_filters
                                                     pcl_segmentation pcl_search pcl_kdtree pcl_sample_consensus)
target_compile_definitions(groundwork-bench-peers PRIVATE GW_BENCH_PEERS=1)
find_package(Open3D QUIET)
find_package(OpenMP QUIET COMPONENTS CXX)
if(Open3D_FOUND AND OpenMP_CXX_FOUND)
  target_sources(groundwork-bench-peers PRIVATE bench/open3d_peer.cpp)
  target_link_libraries(groundwork-bench-peers PRIVATE Open3D::Open3D OpenMP::OpenMP_CXX)
  target_compile_definitions(groundwork-bench-peers PRIVATE GW_HAVE_OPEN3D=1)
  message(STATUS "groundwork bench: Open3D ${Open3D_VERSION} peer enabled")
else()
  message(STATUS "groundwork bench: Open3D not found, the Open3D peer is skipped")
endif()

# The front: its --help text is groundwork-headless --help, written into front_help.cpp after each
# build of groundwork-headless (cmake/front_help.cmake), so the two cannot differ.
set(_front_help ${CMAKE_CURRENT_BINARY_DIR}/front_help.cpp)
add_custom_command(OUTPUT ${_front_help}
                   COMMAND ${CMAKE_COMMAND} -DHEADLESS=$<TARGET_FILE:groundwork-headless> -DOUT=${_front_help}
                           -P ${PROJECT_SOURCE_DIR}/cmake/front_help.cmake
                   DEPENDS groundwork-headless ${PROJECT_SOURCE_DIR}/cmake/front_help.cmake
                   COMMENT "groundwork --help from groundwork-headless --help" VERBATIM)
add_executable(groundwork front_main.cpp ${_front_help})
add_dependencies(groundwork groundwork-headless)

# `groundwork-all` builds the four (scripts/run-sample.sh); the command-line tests depend on all
# of them (tests/CMakeLists.txt). `--target groundwork` alone builds the front and the headless
# executable without the widgets library.
add_custom_target(groundwork-all DEPENDS groundwork groundwork-headless groundwork-gui groundwork-bench-peers)

# Start-up (docs/install.md): record only the libraries an executable uses, and let the linker
# optimise the symbol hash tables.
foreach(_exe groundwork groundwork-headless groundwork-gui groundwork-bench-peers)
  target_link_options(${_exe} PRIVATE -Wl,--as-needed -Wl,-O1)
endforeach()
