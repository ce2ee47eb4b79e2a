# app/: the `groundwork` executable. main.cpp only dispatches; each subcommand lives in commands/.
# window/ composes the workbench's main window from the widgets library.
file(GLOB _command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
file(GLOB _window_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/window/*.cpp)
add_executable(groundwork main.cpp ${_command_sources} ${_window_sources})
target_include_directories(groundwork PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(groundwork PRIVATE gw::pipeline gw::widgets Qt6::Core)
