# pipeline/: the GUI-free core library. Each stage folder builds one static library gw_<stage>;
# gw::pipeline bundles them all. The rules at the end of this file stop the configure step when
# they are broken:
#   - a stage links only the stages before it in GW_STAGE_FOLDERS;
#   - no stage links QtWidgets, QtGui, VTK or pcl_io (whose Debian build depends on 30 VTK
#     libraries), directly or through what it links: the headless commands load none of them
#     (docs/install.md; tests/app/headless_libraries_test.cpp checks the running process). PCD and
#     PLY files are read and written by sensors/ itself; OpenCV's imgcodecs is loaded on first use
#     (core/image_codecs.h), never linked.

function(gw_add_stage name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LINKS" ${ARGN})
  add_library(gw_${name} STATIC ${ARG_SOURCES})
  target_include_directories(gw_${name} PUBLIC ${PROJECT_SOURCE_DIR}/pipeline)
  target_link_libraries(gw_${name} PUBLIC ${ARG_LINKS})
  if(name IN_LIST GW_HOT_STAGES)
    target_compile_options(gw_${name} PRIVATE -O3)  # per-pixel and per-point loops vectorise
  endif()
  gw_unity_build(gw_${name})  # the stage's sources compile in batches (root CMakeLists.txt)
  # moc runs only for a stage whose files declare a Qt meta-object; the others skip the autogen
  # step and its empty compile (most stages have no Qt at all).
  file(GLOB _stage_files ${CMAKE_CURRENT_SOURCE_DIR}/*.h ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  set(_moc OFF)
  foreach(_f IN LISTS _stage_files)
    file(STRINGS ${_f} _hit REGEX "Q_OBJECT|Q_GADGET|Q_NAMESPACE" LIMIT_COUNT 1)
    if(_hit)
      set(_moc ON)
      break()
    endif()
  endforeach()
  set_target_properties(gw_${name} PROPERTIES AUTOMOC ${_moc})
  set_property(GLOBAL APPEND PROPERTY GW_PIPELINE_STAGES gw_${name})
endfunction()

# In dependency order: a stage may link only the stages before it.
set(GW_STAGE_FOLDERS
  core projection sensors preprocess segmentation confidence markers perception calibration worldgen
  models plan physics prompts loop archive robot rosbridge recordings foxglove document eval)
# Stages built at -O3 (the rest at the build type's -O2).
set(GW_HOT_STAGES projection sensors preprocess segmentation confidence markers perception)
foreach(_folder IN LISTS GW_STAGE_FOLDERS)
  add_subdirectory(${_folder})
endforeach()

get_property(_stages GLOBAL PROPERTY GW_PIPELINE_STAGES)
add_library(gw_pipeline INTERFACE)
target_link_libraries(gw_pipeline INTERFACE ${_stages})
add_library(gw::pipeline ALIAS gw_pipeline)

# A target's link closure: every library reached through LINK_LIBRARIES and
# INTERFACE_LINK_LIBRARIES; `via` names the first library on the way (for the message).
function(gw_link_closure target out)
  set(_seen "")
  set(_todo ${target})
  while(_todo)
    list(POP_FRONT _todo _t)
    if(NOT TARGET ${_t})
      continue()
    endif()
    get_target_property(_type ${_t} TYPE)
    set(_deps "")
    if(NOT _type STREQUAL "INTERFACE_LIBRARY")
      get_target_property(_direct ${_t} LINK_LIBRARIES)
      if(_direct)
        list(APPEND _deps ${_direct})
      endif()
    endif()
    get_target_property(_iface ${_t} INTERFACE_LINK_LIBRARIES)
    if(_iface)
      list(APPEND _deps ${_iface})
    endif()
    foreach(_d IN LISTS _deps)
      string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" _d "${_d}")
      if(_d STREQUAL "" OR _d IN_LIST _seen)
        continue()
      endif()
      list(APPEND _seen ${_d})
      list(APPEND _todo ${_d})
    endforeach()
  endwhile()
  set(${out} ${_seen} PARENT_SCOPE)
endfunction()

set(_stage_index 0)
foreach(_folder IN LISTS GW_STAGE_FOLDERS)
  set(_stage gw_${_folder})
  get_target_property(_links ${_stage} LINK_LIBRARIES)
  foreach(_lib IN LISTS _links)
    if(_lib MATCHES "^gw_(.*)$")
      list(FIND GW_STAGE_FOLDERS ${CMAKE_MATCH_1} _dep_index)
      if(_dep_index LESS 0 OR NOT _dep_index LESS _stage_index)
        message(FATAL_ERROR "${_stage} links ${_lib}, which is not a stage before it in GW_STAGE_FOLDERS")
      endif()
    endif()
  endforeach()
  gw_link_closure(${_stage} _closure)
  foreach(_lib IN LISTS _closure)
    if(_lib MATCHES "Qt6::Widgets|Qt6::Gui|Qt6::OpenGL|VTK::|^vtk|GUISupportQt|^pcl_io|^pcl_visualization|^opencv_imgcodecs$")
      message(FATAL_ERROR "${_stage} links ${_lib} (directly or through what it links): "
                          "pipeline/ must stay free of QtWidgets, QtGui, VTK, pcl_io and a linked imgcodecs")
    endif()
  endforeach()
  math(EXPR _stage_index "${_stage_index} + 1")
endforeach()
