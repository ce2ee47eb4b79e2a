# widgets/: Qt6 widgets and the VTK 3D view of the workbench, on top of gw::pipeline.
file(GLOB_RECURSE _widget_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(_widget_sources)
  add_library(gw_widgets STATIC ${_widget_sources})
  target_include_directories(gw_widgets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(gw_widgets PUBLIC gw::pipeline Qt6::Widgets)
  add_library(gw::widgets ALIAS gw_widgets)
endif()
