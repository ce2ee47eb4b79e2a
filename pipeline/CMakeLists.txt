# pipeline/: the GUI-free core library. Each stage folder builds one static library gw_<stage>;
# gw::pipeline bundles them all. The rules at the end of this file stop the configure step when
# they are broken:
#   - a stage links only the stages it declares in USES, the uses form no cycle, and a stage's
#     files include only itself and the stages it uses (cmake/stages.cmake);
#   - the plan stage (the verifier) links no libcurl, directly or through what it links;
#   - no stage links QtWidgets, QtGui, VTK or pcl_io (whose Debian build depends on 30 VTK
#     libraries), directly or through what it links: the headless commands load none of them
#     (docs/install.md; tests/app/headless_libraries_test.cpp checks the running process). PCD and
#     PLY files are read and written by sensors/ itself; OpenCV's imgcodecs is loaded on first use
#     (core/image_codecs.h), never linked.

include(${PROJECT_SOURCE_DIR}/cmake/stages.cmake)  # gw_add_stage, gw_check_stages
set(GW_STAGES_ROOT ${CMAKE_CURRENT_SOURCE_DIR})

# Every folder here with a CMakeLists.txt is a stage; each declares the stages it uses
# (gw_add_stage(<name> USES ...)): no total order, the graph is checked below.
# Stages built at -O3 (the rest at the build type's -O2).
set(GW_HOT_STAGES projection sensors preprocess segmentation confidence markers perception)
gw_stage_folders(${CMAKE_CURRENT_SOURCE_DIR} GW_STAGE_FOLDERS)
foreach(_folder IN LISTS GW_STAGE_FOLDERS)
  add_subdirectory(${_folder})
endforeach()
# Stops on an unknown or cyclic use, a stage in LINKS, or an include of a stage not used; the
# include rule runs again as a build step before any stage compiles (cmake/stages.cmake).
gw_check_stages(GW_STAGE_ORDER)

# The whole pipeline, each stage after the stages it uses.
set(_stages ${GW_STAGE_ORDER})
list(TRANSFORM _stages PREPEND gw_)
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

foreach(_folder IN LISTS GW_STAGE_ORDER)
  set(_stage gw_${_folder})
  gw_link_closure(${_stage} _closure)
  foreach(_lib IN LISTS _closure)
    if(_lib MATCHES "Qt6::Widgets|Qt6::Gui|Qt6::OpenGL|VTK::|^vtk|GUISupportQt|^pcl_io|^pcl_visualization|^opencv_imgcodecs$")
      message(FATAL_ERROR "${_stage} links ${_lib} (directly or through what it links): "
                          "pipeline/ must stay free of QtWidgets, QtGui, VTK, pcl_io and a linked imgcodecs")
    endif()
  endforeach()
endforeach()
# The verifier reads goals and plans as text: the plan stage (and so every command that only
# verifies) links no HTTP client.
gw_link_closure(gw_plan _closure)
foreach(_lib IN LISTS _closure)
  if(_lib MATCHES "CURL|curl|^gw_models$")
    message(FATAL_ERROR "gw_plan links ${_lib} (directly or through what it links): the verifier "
                        "must not link libcurl (the task text is read by the task stage, not models)")
  endif()
endforeach()
