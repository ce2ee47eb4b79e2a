# app/: the `groundwork` executable. main.cpp only dispatches; each subcommand lives in commands/.
file(GLOB _command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
add_executable(groundwork main.cpp ${_command_sources})
target_include_directories(groundwork PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(groundwork PRIVATE gw::pipeline Qt6::Core)
