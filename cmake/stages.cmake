# The pipeline's stages and the rules between them (pipeline/CMakeLists.txt, docs/architecture.md).
# A stage is a folder of pipeline/ whose CMakeLists.txt calls
#   gw_add_stage(<name> USES <stages it uses> SOURCES <files> LINKS <third-party libraries>)
# and builds the static library gw_<name>. USES is the only way a stage links another stage; the
# link order comes from it (CMake orders static libraries by the graph). gw_check_stages() stops
# the configure step when
#   - a stage uses a name that is no stage, names a stage in LINKS instead of USES, or the uses
#     form a cycle (the cycle is printed);
#   - a file of a stage includes "<stage>/..." of a stage that is neither itself nor one it uses
#     (the file and line are printed), or includes "widgets/..." or "app/...".
# The include rule runs again as a build step before any stage compiles (the stamp
# gw_stage_includes depends on every file of every stage), so an include added after the configure
# step is caught by the next build. tests/core/stage_rules_test.cpp plants each broken rule in a
# tiny project that includes this file.
#
# Script mode (the build step): cmake -DGW_STAGE_GRAPH=<graph.cmake> [-DGW_STAMP=<file>] -P stages.cmake

if(CMAKE_SCRIPT_MODE_FILE)
  cmake_minimum_required(VERSION 3.22)  # the policies of a project (IN_LIST, ...)
endif()
set(GW_STAGES_CMAKE_FILE ${CMAKE_CURRENT_LIST_FILE})

# The stage folders of `root` (sub-folders with a CMakeLists.txt), sorted.
function(gw_stage_folders root out)
  file(GLOB _entries LIST_DIRECTORIES true RELATIVE ${root} ${root}/*)
  set(_folders "")
  foreach(_e IN LISTS _entries)
    if(IS_DIRECTORY ${root}/${_e} AND EXISTS ${root}/${_e}/CMakeLists.txt)
      list(APPEND _folders ${_e})
    endif()
  endforeach()
  list(SORT _folders)
  set(${out} ${_folders} PARENT_SCOPE)
endfunction()

function(gw_add_stage name)
  cmake_parse_arguments(ARG "" "" "USES;SOURCES;LINKS" ${ARGN})
  foreach(_lib IN LISTS ARG_LINKS)
    if(_lib MATCHES "^gw_")
      message(FATAL_ERROR "Stage rules (cmake/stages.cmake):\n  ${CMAKE_CURRENT_LIST_FILE}: "
                          "stage ${name} names ${_lib} in LINKS: a stage another stage uses goes in "
                          "USES (without gw_)")
    endif()
  endforeach()
  add_library(gw_${name} STATIC ${ARG_SOURCES})
  target_include_directories(gw_${name} PUBLIC ${GW_STAGES_ROOT})
  set(_uses_targets ${ARG_USES})
  list(TRANSFORM _uses_targets PREPEND gw_)
  target_link_libraries(gw_${name} PUBLIC ${_uses_targets} ${ARG_LINKS})
  if(name IN_LIST GW_HOT_STAGES)
    target_compile_options(gw_${name} PRIVATE -O3)  # per-pixel and per-point loops vectorise
  endif()
  if(COMMAND gw_unity_build)
    gw_unity_build(gw_${name})  # the stage's sources compile in batches (root CMakeLists.txt)
  endif()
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
  set_property(GLOBAL APPEND PROPERTY GW_STAGE_NAMES ${name})
  set_property(GLOBAL PROPERTY GW_STAGE_USES_${name} "${ARG_USES}")
  set_property(GLOBAL PROPERTY GW_STAGE_DIR_${name} ${CMAKE_CURRENT_SOURCE_DIR})
endfunction()

# Errors of the include rule for one stage, appended to `errors_var` (one per line).
# `uses` is the stage's USES list, `stages` every stage's name.
function(gw_stage_include_errors stage dir uses stages errors_var)
  set(_errors ${${errors_var}})
  file(GLOB_RECURSE _files ${dir}/*.h ${dir}/*.hpp ${dir}/*.cpp ${dir}/*.cc)
  list(SORT _files)
  foreach(_f IN LISTS _files)
    file(STRINGS ${_f} _includes REGEX "^[ \t]*#[ \t]*include[ \t]*\"[A-Za-z0-9_]+/")
    foreach(_inc IN LISTS _includes)
      string(REGEX MATCH "\"([A-Za-z0-9_]+)/" _m "${_inc}")
      set(_folder ${CMAKE_MATCH_1})
      if(_folder STREQUAL stage OR _folder IN_LIST uses)
        continue()
      endif()
      if(NOT (_folder IN_LIST stages OR _folder STREQUAL "widgets" OR _folder STREQUAL "app"))
        continue()  # a third-party folder ("nlohmann/json.hpp" written with quotes)
      endif()
      # The line number, only for a broken include: the lines before its first occurrence.
      file(READ ${_f} _text)
      string(FIND "${_text}" "${_inc}" _pos)
      string(SUBSTRING "${_text}" 0 ${_pos} _before)
      string(REGEX MATCHALL "\n" _newlines "${_before}")
      list(LENGTH _newlines _line)
      math(EXPR _line "${_line} + 1")
      string(STRIP "${_inc}" _shown)
      if(_folder IN_LIST stages)
        string(REPLACE ";" " " _uses_text "${uses}")
        if(_uses_text STREQUAL "")
          set(_uses_text "nothing")
        endif()
        set(_why "stage ${stage} does not use ${_folder} (it uses ${_uses_text}: USES in ${dir}/CMakeLists.txt)")
      else()
        set(_why "pipeline/ never includes ${_folder}/")
      endif()
      list(APPEND _errors "${_f}:${_line}: ${_shown}: ${_why}")
    endforeach()
  endforeach()
  set(${errors_var} ${_errors} PARENT_SCOPE)
endfunction()

# The include rule over a stage graph: GW_STAGE_NAMES, GW_STAGE_USES_<name>, GW_STAGE_DIR_<name>
# as variables. Stops with every broken include listed.
function(gw_check_stage_includes_in_graph)
  set(_errors "")
  foreach(_s IN LISTS GW_STAGE_NAMES)
    gw_stage_include_errors(${_s} "${GW_STAGE_DIR_${_s}}" "${GW_STAGE_USES_${_s}}" "${GW_STAGE_NAMES}" _errors)
  endforeach()
  if(_errors)
    list(LENGTH _errors _count)
    string(REPLACE ";" "\n  " _text "${_errors}")
    message(FATAL_ERROR "${_count} include(s) of a stage the including stage does not use:\n  ${_text}\n"
                        "Add the stage to USES in the stage's CMakeLists.txt (a cycle is refused), "
                        "or include only what the stage uses.")
  endif()
endfunction()

# Depth-first walk for the cycle check; `path` is the stack of stages being visited.
function(_gw_stage_visit stage path)
  get_property(_done GLOBAL PROPERTY GW_STAGE_VISITED_${stage})
  if(_done)
    return()
  endif()
  if(stage IN_LIST path)
    list(FIND path ${stage} _at)
    list(SUBLIST path ${_at} -1 _cycle)
    list(APPEND _cycle ${stage})
    string(REPLACE ";" " -> " _cycle "${_cycle}")
    message(FATAL_ERROR "Stage rules (cmake/stages.cmake):\n  The stages' USES form a cycle: ${_cycle}")
  endif()
  list(APPEND path ${stage})
  get_property(_uses GLOBAL PROPERTY GW_STAGE_USES_${stage})
  foreach(_u IN LISTS _uses)
    _gw_stage_visit(${_u} "${path}")
  endforeach()
  set_property(GLOBAL PROPERTY GW_STAGE_VISITED_${stage} TRUE)
  set_property(GLOBAL APPEND PROPERTY GW_STAGE_ORDER ${stage})  # after everything it uses
endfunction()

# Call after every stage's add_subdirectory. Sets `order_out` to the stages with each one after
# every stage it uses, and writes the graph for the build step's include check.
function(gw_check_stages order_out)
  get_property(_names GLOBAL PROPERTY GW_STAGE_NAMES)
  foreach(_s IN LISTS _names)
    get_property(_uses GLOBAL PROPERTY GW_STAGE_USES_${_s})
    get_property(_dir GLOBAL PROPERTY GW_STAGE_DIR_${_s})
    foreach(_u IN LISTS _uses)
      if(NOT _u IN_LIST _names)
        string(REPLACE ";" " " _all "${_names}")
        message(FATAL_ERROR "Stage rules (cmake/stages.cmake):\n  ${_dir}/CMakeLists.txt: stage ${_s} "
                            "uses ${_u}, which is no stage (the stages: ${_all})")
      endif()
      if(_u STREQUAL _s)
        message(FATAL_ERROR "Stage rules (cmake/stages.cmake):\n  ${_dir}/CMakeLists.txt: stage ${_s} lists itself in USES")
      endif()
    endforeach()
  endforeach()
  set_property(GLOBAL PROPERTY GW_STAGE_ORDER "")
  foreach(_s IN LISTS _names)
    _gw_stage_visit(${_s} "")
  endforeach()
  get_property(_order GLOBAL PROPERTY GW_STAGE_ORDER)

  set(_graph "# Written by cmake/stages.cmake at the configure step: the stages and what each uses.\n")
  string(APPEND _graph "set(GW_STAGE_NAMES \"${_names}\")\n")
  set(GW_STAGE_NAMES ${_names})
  set(_depends ${GW_STAGES_CMAKE_FILE})
  foreach(_s IN LISTS _names)
    get_property(GW_STAGE_USES_${_s} GLOBAL PROPERTY GW_STAGE_USES_${_s})
    get_property(GW_STAGE_DIR_${_s} GLOBAL PROPERTY GW_STAGE_DIR_${_s})
    string(APPEND _graph "set(GW_STAGE_USES_${_s} \"${GW_STAGE_USES_${_s}}\")\n"
                         "set(GW_STAGE_DIR_${_s} \"${GW_STAGE_DIR_${_s}}\")\n")
    file(GLOB_RECURSE _files ${GW_STAGE_DIR_${_s}}/*.h ${GW_STAGE_DIR_${_s}}/*.hpp
                             ${GW_STAGE_DIR_${_s}}/*.cpp ${GW_STAGE_DIR_${_s}}/*.cc)
    list(APPEND _depends ${_files})
  endforeach()
  gw_check_stage_includes_in_graph()

  set(_graph_file ${CMAKE_CURRENT_BINARY_DIR}/stage_graph.cmake)
  file(CONFIGURE OUTPUT ${_graph_file} CONTENT "${_graph}")
  set(_stamp ${CMAKE_CURRENT_BINARY_DIR}/stage_includes.stamp)
  add_custom_command(OUTPUT ${_stamp}
                     COMMAND ${CMAKE_COMMAND} -DGW_STAGE_GRAPH=${_graph_file} -DGW_STAMP=${_stamp}
                             -P ${GW_STAGES_CMAKE_FILE}
                     DEPENDS ${_graph_file} ${_depends}
                     COMMENT "Checking the stages' includes against their USES"
                     VERBATIM)
  add_custom_target(gw_stage_includes DEPENDS ${_stamp})
  foreach(_s IN LISTS _names)
    add_dependencies(gw_${_s} gw_stage_includes)
  endforeach()
  set(${order_out} ${_order} PARENT_SCOPE)
endfunction()

if(CMAKE_SCRIPT_MODE_FILE STREQUAL CMAKE_CURRENT_LIST_FILE)
  if(NOT GW_STAGE_GRAPH)
    message(FATAL_ERROR "stages.cmake: give the stage graph: cmake -DGW_STAGE_GRAPH=<file> -P stages.cmake")
  endif()
  if(NOT EXISTS ${GW_STAGE_GRAPH})
    message(FATAL_ERROR "stages.cmake: ${GW_STAGE_GRAPH}: no such file (configure the build again)")
  endif()
  include(${GW_STAGE_GRAPH})
  gw_check_stage_includes_in_graph()
  if(GW_STAMP)
    file(TOUCH ${GW_STAMP})
  endif()
endif()
