# tests/: one QtTest executable per tests/<stage>/<unit>_test.cpp, registered with CTest.
# Tests find the shared sensor data through GW_DATA_DIR and write into their own build folder.
# A test whose name ends in _gui_test links the widgets library and needs an X display (Xvfb).
set(GW_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Folder of shared sensor data")
set(GW_SPEC_DIR "${PROJECT_SOURCE_DIR}/../shared/spec" CACHE PATH "Folder of shared API specs")

file(GLOB_RECURSE _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(_src IN LISTS _tests)
  get_filename_component(_name ${_src} NAME_WE)
  get_filename_component(_dir ${_src} DIRECTORY)
  file(GLOB _helpers ${_dir}/support/*.cpp)
  add_executable(${_name} ${_src} ${_helpers})
  target_include_directories(${_name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${_dir})
  target_link_libraries(${_name} PRIVATE gw::pipeline Qt6::Test Qt6::Core)
  if(_name MATCHES "_gui_test$")
    target_link_libraries(${_name} PRIVATE gw::widgets)
  endif()
  target_compile_definitions(${_name} PRIVATE
    GW_DATA_DIR="${GW_DATA_DIR}" GW_SPEC_DIR="${GW_SPEC_DIR}"
    GW_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GW_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp/${_name}")
  if(_dir MATCHES "/tests/app$")
    # Command-line tests run the built executable as a user would; they never link it.
    add_dependencies(${_name} groundwork)
    target_compile_definitions(${_name} PRIVATE GW_GROUNDWORK_BIN="$<TARGET_FILE:groundwork>")
  endif()
  add_test(NAME ${_name} COMMAND ${_name})
  set_tests_properties(${_name} PROPERTIES TIMEOUT 600)
endforeach()
