# widgets/: the workbench on top of gw::pipeline, in two libraries, one above the other:
#   gw_session  session/: the Workbench and its facets, the session file format, settings
#               persistence, the API key store, the plan editing's undo stack, the compiled-in
#               resources. Qt Core and Gui only, never QtWidgets (checked below).
#   gw_widgets  every other folder: the panels, Qt6 widgets and the VTK 3D view; links gw_session.
# VTK is linked module by module (never VTK::GUISupportQt, which Debian builds against Qt5): the
# 3D view renders offscreen through GLX and paints the read-back image (docs/architecture.md).
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel CommonTransforms FiltersSources
                                     RenderingCore RenderingOpenGL2)
find_package(X11 REQUIRED)  # to ask whether a display is there before VTK aborts without one
find_package(Qt6Keychain REQUIRED)  # a remembered API key goes to the desktop keyring

file(GLOB _session_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/session/*.cpp)
add_library(gw_session STATIC ${_session_sources} ${PROJECT_SOURCE_DIR}/resources/groundwork.qrc)
set_target_properties(gw_session PROPERTIES AUTORCC ON)
target_include_directories(gw_session PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gw_session PUBLIC gw::pipeline Qt6::Core Qt6::Gui)
target_link_libraries(gw_session PRIVATE Qt6Keychain::Qt6Keychain)
# Unity build (qs() is core/qstring.h's, so no file needs compiling on its own).
gw_unity_build(gw_session)
add_library(gw::session ALIAS gw_session)

file(GLOB_RECURSE _widget_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER _widget_sources EXCLUDE REGEX "/widgets/session/")
if(_widget_sources)
  add_library(gw_widgets STATIC ${_widget_sources})
  target_include_directories(gw_widgets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(gw_widgets PUBLIC gw::session gw::pipeline Qt6::Widgets Qt6::Charts)
  target_link_libraries(gw_widgets PRIVATE VTK::CommonCore VTK::CommonDataModel VTK::CommonTransforms
                                           VTK::FiltersSources VTK::RenderingCore
                                           VTK::RenderingOpenGL2 X11::X11)
  vtk_module_autoinit(TARGETS gw_widgets MODULES VTK::RenderingOpenGL2)
  # Unity build. Compiled on their own, not for a name clash: display_probe.cpp, whose Xlib.h
  # macros (None, Status, ...) break the Qt headers after it; offscreen_scene.cpp, which takes
  # scene_actors.h's names unqualified (a using-directive that must not reach the batch's other files).
  gw_unity_build(gw_widgets)
  foreach(_own scene3d/display_probe scene3d/offscreen_scene)
    set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/${_own}.cpp
                                PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  endforeach()
  add_library(gw::widgets ALIAS gw_widgets)
endif()

# The layering, checked at configure time: gw_session links no QtWidgets and no VTK, directly or
# through what it links (gw_link_closure, pipeline/CMakeLists.txt), and no file of session/
# includes a header of a panel folder (the panels sit above it; include paths alone would allow it).
gw_link_closure(gw_session _session_closure)
foreach(_lib IN LISTS _session_closure)
  if(_lib MATCHES "Qt6::Widgets|Qt6::Charts|Qt6::OpenGLWidgets|VTK::|^vtk|GUISupportQt|^gw_widgets$")
    message(FATAL_ERROR "gw_session links ${_lib} (directly or through what it links): "
                        "widgets/session must stay below the panels, with Qt Core and Gui only")
  endif()
endforeach()
# The panels' headers by name: calibration/ and plan/ are pipeline stages' folders as well.
file(GLOB_RECURSE _panel_headers RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
list(FILTER _panel_headers EXCLUDE REGEX "^session/")
file(GLOB _session_files ${CMAKE_CURRENT_SOURCE_DIR}/session/*.h ${CMAKE_CURRENT_SOURCE_DIR}/session/*.cpp)
foreach(_file IN LISTS _session_files)
  file(STRINGS ${_file} _includes REGEX "^[ \t]*#[ \t]*include")
  foreach(_line IN LISTS _includes)
    if(_line MATCHES "<Q(Widget|Dialog|FileDialog|MessageBox|MainWindow|Application|AbstractItemView|Layout|Label|PushButton)[A-Za-z]*>|<QtWidgets")
      message(FATAL_ERROR "${_file}: ${_line}: widgets/session uses no QtWidgets header")
    endif()
    foreach(_header IN LISTS _panel_headers)
      if(_line MATCHES "\"${_header}\"")
        message(FATAL_ERROR "${_file}: ${_line}: widgets/session includes no panel header (the panels sit above it)")
      endif()
    endforeach()
  endforeach()
endforeach()
