# rosbridge: the rosbridge v2 client (JSON over the transport stage's WebSocket link) that carries
# approved plans to a robot and live sensor topics back as a frame source (transport's live-source
# policy and ROS message codecs). QtCore and QtWebSockets only, never QtWidgets.
file(GLOB _link_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
gw_add_stage(rosbridge
  USES core sensors plan robot transport
  SOURCES ${_link_sources}
  LINKS Qt6::Core Qt6::WebSockets Eigen3::Eigen
        nlohmann_json::nlohmann_json)
set_target_properties(gw_rosbridge PROPERTIES AUTOMOC ON)
