# widgets/: Qt6 widgets and the VTK 3D view of the workbench, on top of gw::pipeline.
# VTK is linked module by module (never VTK::GUISupportQt, which Debian builds against Qt5): the
# 3D view renders offscreen through GLX and paints the read-back image (docs/architecture.md).
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel CommonTransforms FiltersSources
                                     RenderingCore RenderingOpenGL2)
find_package(X11 REQUIRED)  # to ask whether a display is there before VTK aborts without one
find_package(Qt6Keychain REQUIRED)  # a remembered API key goes to the desktop keyring

file(GLOB_RECURSE _widget_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(_widget_sources)
  add_library(gw_widgets STATIC ${_widget_sources} ${PROJECT_SOURCE_DIR}/resources/groundwork.qrc)
  set_target_properties(gw_widgets PROPERTIES AUTORCC ON)
  target_include_directories(gw_widgets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(gw_widgets PUBLIC gw::pipeline Qt6::Widgets Qt6::Charts)
  target_link_libraries(gw_widgets PRIVATE VTK::CommonCore VTK::CommonDataModel VTK::CommonTransforms
                                           VTK::FiltersSources VTK::RenderingCore
                                           VTK::RenderingOpenGL2 X11::X11 Qt6Keychain::Qt6Keychain)
  vtk_module_autoinit(TARGETS gw_widgets MODULES VTK::RenderingOpenGL2)
  # Unity build. Compiled on their own, not for a name clash: display_probe.cpp, whose Xlib.h
  # macros (None, Status, ...) break the Qt headers after it; offscreen_scene.cpp, whose Impl holds
  # a type from its anonymous namespace (-Wsubobject-linkage outside the main file).
  gw_unity_build(gw_widgets)
  foreach(_own scene3d/display_probe scene3d/offscreen_scene)
    set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/${_own}.cpp
                                PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  endforeach()
  add_library(gw::widgets ALIAS gw_widgets)
endif()
