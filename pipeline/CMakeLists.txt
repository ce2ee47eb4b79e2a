# pipeline/: the GUI-free core library. It must never link QtWidgets or VTK: the check at the end
# of this file stops the configure step if any pipeline target does.
#
# Each stage folder builds one static library gw_<stage>; gw::pipeline bundles them all.

function(gw_add_stage name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LINKS" ${ARGN})
  add_library(gw_${name} STATIC ${ARG_SOURCES})
  target_include_directories(gw_${name} PUBLIC ${PROJECT_SOURCE_DIR}/pipeline)
  target_link_libraries(gw_${name} PUBLIC ${ARG_LINKS})
  set_property(GLOBAL APPEND PROPERTY GW_PIPELINE_STAGES gw_${name})
endfunction()

# In dependency order: a stage may link only the stages above it.
set(GW_STAGE_FOLDERS
  core registration sensors preprocess segmentation confidence markers perception
  models prompts plan loop archive robot link
  CACHE STRING "Pipeline stage folders to build, in dependency order")
foreach(_folder IN LISTS GW_STAGE_FOLDERS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_folder}/CMakeLists.txt)
    add_subdirectory(${_folder})
  endif()
endforeach()

get_property(_stages GLOBAL PROPERTY GW_PIPELINE_STAGES)
add_library(gw_pipeline INTERFACE)
target_link_libraries(gw_pipeline INTERFACE ${_stages})
add_library(gw::pipeline ALIAS gw_pipeline)

foreach(_stage IN LISTS _stages)
  get_target_property(_links ${_stage} LINK_LIBRARIES)
  foreach(_lib IN LISTS _links)
    if(_lib MATCHES "Qt6::Widgets|Qt6::OpenGL|VTK::|vtk")
      message(FATAL_ERROR "${_stage} links ${_lib}: pipeline/ must stay free of QtWidgets and VTK")
    endif()
  endforeach()
endforeach()
