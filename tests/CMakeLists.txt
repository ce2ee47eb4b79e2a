# tests/: one QtTest test per tests/<stage>/<unit>_test.cpp, registered with CTest; a folder's
# tests build into one executable (below).
# Tests find the shared sensor data through GW_DATA_DIR; each writes into its own scratch folder,
# tmp/<test> under this build folder, given at run time as the environment variable GW_TEST_TMP.
# A test whose name ends in _gui_test links the widgets library and needs an X display (Xvfb);
# one in tests/session/ links the session library alone (the Workbench without widgets).
#
# Build time: the support code of a folder (tests/<stage>/support/*.cpp) compiles once into
# gw_test_support_<stage>; every test shares one precompiled header of the heavy headers;
# tests build at -O1 with line tables only (-g1: backtraces name file and line; a test TU
# compiles in about half the CPU time of -g and its object is a fifth of the size, which the
# ~80 test links feel too). GW_TEST_DEBUG_INFO=-g gives gdb the tests' locals back.
set(GW_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Folder of shared sensor data")
set(GW_SPEC_DIR "${PROJECT_SOURCE_DIR}/../shared/spec" CACHE PATH "Folder of shared API specs")

set(GW_TEST_DEBUG_INFO "-g1" CACHE STRING "Debug-info flag of the tests (-g1 line tables, -g full)")
set(_test_flags -O1 ${GW_TEST_DEBUG_INFO})
set(_test_definitions GW_DATA_DIR="${GW_DATA_DIR}" GW_SPEC_DIR="${GW_SPEC_DIR}"
                      GW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Precompiled headers: one for the tests without widgets and one for the _gui_tests (QtTest's
# headers depend on QT_WIDGETS_LIB, so the two cannot share one).
foreach(_pch gw_test_pch gw_test_pch_gui)
  add_library(${_pch} STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/pch.cpp)
  target_link_libraries(${_pch} PUBLIC gw::pipeline Qt6::Test Qt6::Core)
  target_compile_options(${_pch} PRIVATE ${_test_flags})
  target_compile_definitions(${_pch} PRIVATE ${_test_definitions})
  target_precompile_headers(${_pch} PRIVATE
    <QtTest/QtTest> <nlohmann/json.hpp> <Eigen/Core> <Eigen/Geometry> <opencv2/core.hpp>
    <string> <vector> <memory> <filesystem> <functional>)
endforeach()
target_link_libraries(gw_test_pch_gui PUBLIC gw::widgets)

# Support folders that drive widgets.
set(_support_uses_widgets widgets)

file(GLOB _support_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*/support)
foreach(_support IN LISTS _support_dirs)
  file(GLOB _helpers ${_support}/*.cpp)
  if(NOT _helpers)
    continue()
  endif()
  get_filename_component(_folder_dir ${_support} DIRECTORY)
  get_filename_component(_folder ${_folder_dir} NAME)
  set(_lib gw_test_support_${_folder})
  add_library(${_lib} STATIC ${_helpers})
  target_include_directories(${_lib} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${_folder_dir})
  target_link_libraries(${_lib} PUBLIC gw::pipeline Qt6::Test Qt6::Core opencv_imgcodecs)
  if(_folder IN_LIST _support_uses_widgets)
    target_link_libraries(${_lib} PUBLIC gw::widgets)
  endif()
  target_compile_options(${_lib} PRIVATE ${_test_flags})
  target_compile_definitions(${_lib} PUBLIC ${_test_definitions})
  if(_folder STREQUAL "app")
    add_dependencies(${_lib} groundwork)
    target_compile_definitions(${_lib} PUBLIC GW_GROUNDWORK_BIN="$<TARGET_FILE:groundwork>")
  endif()
endforeach()

# The recordings tests run the npm MCAP writer as the model tests run their npm peers.
target_link_libraries(gw_test_support_recordings PUBLIC gw_test_support_models)
# The command-line tests execute on the rosbridge test peer (support/rosbridge_execute.h).
target_link_libraries(gw_test_support_app PUBLIC gw_test_support_rosbridge)
# So does the workbench's re-plan flow, on a robot behind rosbridge.
target_link_libraries(gw_test_support_widgets PUBLIC gw_test_support_rosbridge)
# The Foxglove tests run an npm server on the shared frames, compared as the recordings tests do;
# the workbench one drives the widgets.
target_link_libraries(gw_test_support_foxglove PUBLIC gw_test_support_recordings)

# Skips show: CTest has no state per test function, so a test (file) is reported Skipped when
# none of its functions failed and at least one skipped (QSKIP); its output says which and why,
# and QtTest's totals line counts them. The rule reads that totals line ("Totals: 7 passed,
# 0 failed, 1 skipped, ..."), not the exit status: CTest's skip rule wins over a failing exit
# status, so it must not match when a function failed (", 0 failed" is not in ", 10 failed"), and
# a crash prints no totals line at all. Under CI nothing skips (tests/support/under_ci.h).
set(_skipped_totals "Totals: [0-9]+ passed, 0 failed, [1-9][0-9]* skipped")

# send_safety_test (about 100 s, most of it waiting on the rosbridge peer's replies) runs as three
# CTest entries, one per kind of robot: PART=its QtTest functions.
set(_split_send_safety_test
    "simulated_arm=the_plan_pool_is_clean_where_the_arm_reaches_the_cube random_sessions_never_start_an_unapproved_or_stale_step_on_the_simulated_arm"
    "rosbridge=random_sessions_never_send_an_unapproved_or_stale_plan_over_rosbridge"
    "broken_wiring=a_broken_wiring_is_caught")

# One executable per folder and kind: tests/<stage>/*_test.cpp build <stage>_tests, the folder's
# _gui_tests (and all of tests/widgets/) <stage>_gui_tests. Each file registers its QtTest class
# under its own name (tests/support/test_main.h) and CTest runs it as `<stage>_tests <name>`, one
# entry per file. A folder's files compile together in unity batches of
# GW_TEST_UNITY_BATCH files: the files of a batch share their template instantiations (JSON,
# Eigen, QtTest) and one load of the precompiled header, which were most of a test file's compile
# time, and the folder links once (GW_UNITY_BUILD=OFF compiles them file by file, as it does the
# libraries). Each file's code sits in a namespace named after the file, so its helpers never meet
# another file's.
set(GW_TEST_UNITY_BATCH 8 CACHE STRING "Test files compiled together in one unity batch (0: a folder's files in one)")

add_library(gw_test_main STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/test_main.cpp)
target_include_directories(gw_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gw_test_main PUBLIC Qt6::Test Qt6::Core)
target_compile_options(gw_test_main PRIVATE ${_test_flags})
target_compile_definitions(gw_test_main PRIVATE GW_TEST_TMP_ROOT="${CMAKE_CURRENT_BINARY_DIR}/tmp")

set(_tests_using_pcl_libraries obstacles_test bad_input_test lidar_input_test pcd_input_test cloud_export_test
                                segmenters_test preprocess_test)
# Tests that compose the executable's real main window: they link its library (app/CMakeLists.txt).
set(_tests_with_window main_window_gui_test workbench_state_gui_test window_size_gui_test)
file(GLOB_RECURSE _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
set(_groups)
foreach(_src IN LISTS _tests)
  get_filename_component(_name ${_src} NAME_WE)
  get_filename_component(_dir ${_src} DIRECTORY)
  get_filename_component(_folder ${_dir} NAME)
  if(_name MATCHES "_gui_test$" OR _folder STREQUAL "widgets")
    set(_group ${_folder}_gui_tests)
  else()
    set(_group ${_folder}_tests)
  endif()
  if(NOT TARGET ${_group})
    add_executable(${_group})
    list(APPEND _groups ${_group})
    set_target_properties(${_group} PROPERTIES AUTOMOC OFF UNITY_BUILD ${GW_UNITY_BUILD} UNITY_BUILD_MODE BATCH
                                               UNITY_BUILD_BATCH_SIZE ${GW_TEST_UNITY_BATCH})
    target_include_directories(${_group} PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/${_group}_autogen/include
                                                 ${CMAKE_CURRENT_SOURCE_DIR} ${_dir})
    # opencv_imgcodecs: tests write and read their images with OpenCV directly (the pipeline loads
    # it on first use, core/image_codecs.h).
    target_link_libraries(${_group} PRIVATE gw_test_main gw::pipeline Qt6::Test Qt6::Core opencv_imgcodecs)
    # g++ warns where a file of a batch (an included file, to it) gives its named namespace a type
    # that uses its anonymous namespace: right for a header, wrong for these.
    target_compile_options(${_group} PRIVATE ${_test_flags} $<$<CXX_COMPILER_ID:GNU>:-Wno-subobject-linkage>)
    target_compile_definitions(${_group} PRIVATE ${_test_definitions})
    if(TARGET gw_test_support_${_folder})
      target_link_libraries(${_group} PRIVATE gw_test_support_${_folder})
    endif()
    if(_folder STREQUAL "eval")  # the campaign test serves an OpenAI-compatible API locally
      target_link_libraries(${_group} PRIVATE gw_test_support_models)
    endif()
    if(_folder STREQUAL "document")  # the live input's test streams from the rosbridge test peer
      target_link_libraries(${_group} PRIVATE gw_test_support_rosbridge)
    endif()
    if(_folder STREQUAL "archive")  # the archive tests drive the loop with its scripted doubles
      target_link_libraries(${_group} PRIVATE gw_test_support_loop)
    endif()
    if(_folder STREQUAL "session")
      # The Workbench below the panels: gw_session alone (Qt Core and Gui, no QtWidgets). Neither
      # precompiled header fits (QT_GUI_LIB without QT_WIDGETS_LIB changes QtTest's headers).
      target_link_libraries(${_group} PRIVATE gw::session)
    elseif(_group MATCHES "_gui_tests$")
      target_link_libraries(${_group} PRIVATE gw::widgets)
      target_precompile_headers(${_group} REUSE_FROM gw_test_pch_gui)
    else()
      target_precompile_headers(${_group} REUSE_FROM gw_test_pch)
    endif()
    if(_folder STREQUAL "app")
      # Command-line tests run the built executable as a user would; they never link it. groundwork
      # hands the GUI commands and bench perceive --peers to the other two (app/CMakeLists.txt).
      add_dependencies(${_group} groundwork groundwork-gui groundwork-bench-peers)
      target_compile_definitions(${_group} PRIVATE GW_GROUNDWORK_BIN="$<TARGET_FILE:groundwork>")
    endif()
  endif()
  target_sources(${_group} PRIVATE ${_src})
  # moc: the test file includes its own <name>.moc. moc reads that one file alone, without the
  # include paths: AUTOMOC gives it every include folder, and it then preprocesses the Qt, PCL,
  # OpenCV ... headers the file includes, about 1.5 s of CPU per test for the same output (the
  # test classes' meta-objects need nothing from a header).
  set(_moc ${CMAKE_CURRENT_BINARY_DIR}/${_group}_autogen/include/${_name}.moc)
  add_custom_command(OUTPUT ${_moc}
                     COMMAND Qt6::moc ${_src} -o ${_moc}
                     DEPENDS ${_src} Qt6::moc
                     COMMENT "moc ${_name}.cpp"
                     VERBATIM)
  set_source_files_properties(${_moc} PROPERTIES HEADER_FILE_ONLY ON GENERATED ON)
  set_source_files_properties(${_src} PROPERTIES SKIP_AUTOMOC ON)
  target_sources(${_group} PRIVATE ${_moc})
  if(_name IN_LIST _tests_with_window)
    target_link_libraries(${_group} PRIVATE gw_window)
  endif()
  if(_name STREQUAL "options_test")  # the command line's option layer, linked as the executables link it
    target_link_libraries(${_group} PRIVATE gw_cli)
  endif()
  # These compare with PCL's own code as its users link it: they write their test clouds with
  # PCL's writers (pcl_io), which Groundwork's readers must read as PCL does, or voxel-sample with
  # PCL's VoxelGrid (pcl_filters), or run PCL's own plane fit and clustering as references. The
  # pipeline links none of them (pipeline/CMakeLists.txt).
  if(_name IN_LIST _tests_using_pcl_libraries)
    target_link_libraries(${_group} PRIVATE pcl_io pcl_filters pcl_segmentation pcl_sample_consensus pcl_search pcl_kdtree)
  endif()
  if(_name STREQUAL "stage_rules_test")  # configures and builds a tiny project on cmake/stages.cmake
    target_compile_definitions(${_group} PRIVATE GW_CMAKE_COMMAND="${CMAKE_COMMAND}" GW_CMAKE_GENERATOR="${CMAKE_GENERATOR}")
  endif()
  if(_name STREQUAL "install_tree_test")  # runs `cmake --install` of this build into a scratch prefix
    target_compile_definitions(${_group} PRIVATE GW_CMAKE_COMMAND="${CMAKE_COMMAND}" GW_BUILD_DIR="${PROJECT_BINARY_DIR}")
  endif()
  set(_scratch "${CMAKE_CURRENT_BINARY_DIR}/tmp/${_name}")
  if(DEFINED _split_${_name})
    # A long test whose functions are CTest entries of their own (NAME.PART), so that its parts
    # run side by side with the rest; each part gets its own scratch folder.
    foreach(_part IN LISTS _split_${_name})
      string(REPLACE "=" ";" _part ${_part})
      list(POP_FRONT _part _label)
      string(REPLACE " " ";" _functions "${_part}")
      add_test(NAME ${_name}.${_label} COMMAND ${_group} ${_name} ${_functions})
      set_tests_properties(${_name}.${_label} PROPERTIES TIMEOUT 600
                           ENVIRONMENT "GW_TEST_TMP=${_scratch}/${_label}"
                           SKIP_REGULAR_EXPRESSION "${_skipped_totals}")
    endforeach()
  else()
    add_test(NAME ${_name} COMMAND ${_group} ${_name})
    set_tests_properties(${_name} PROPERTIES TIMEOUT 600 ENVIRONMENT "GW_TEST_TMP=${_scratch}"
                                             SKIP_REGULAR_EXPRESSION "${_skipped_totals}")
  endif()
endforeach()

# The room segmenter's planes are measured against PCL's OrganizedMultiPlaneSegmentation, whose
# normals come from pcl_features' integral images (linked by file: the target's interface drags
# Debian's Qt5 VTK module in, and the rest of PCL it needs comes with the pipeline).
# The pipeline compiles PCL's algorithms from their headers (PCL_NO_PRECOMPILE): so does this test.
# Its own compile definition keeps the file out of the folder's unity batches.
target_link_libraries(segmentation_tests PRIVATE $<TARGET_FILE:pcl_features>)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/segmentation/room_segmenter_test.cpp
                            TARGET_DIRECTORY segmentation_tests PROPERTIES COMPILE_DEFINITIONS PCL_NO_PRECOMPILE)


# The longest tests start first (CTest's initial cost; after one run it keeps its own figures in
# Testing/Temporary/CTestCostData.txt), so on a fresh machine none of them is left running alone at
# the end of `ctest -j 2`. Seconds of wall time on this project's 2-core machine.
set_tests_properties(send_safety_test.rosbridge PROPERTIES COST 80)
set_tests_properties(send_safety_test.simulated_arm PROPERTIES COST 55)
foreach(_long docs_examples_test campaign_test board_calibration_test)
  if(TEST ${_long})
    set_tests_properties(${_long} PROPERTIES COST 25)
  endif()
endforeach()
