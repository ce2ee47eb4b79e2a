# transport: what every live link shares, whatever protocol it speaks: the WebSocket link that
# keeps itself up (reconnects with backoff), the live sources' pairing and hold-and-drop policy
# (only the newest frame is offered), and the ROS message codecs (sensor_msgs Image, CameraInfo,
# PointCloud2 as JSON or CBOR, decoded into Frames and encoded back). The rosbridge client
# (rosbridge/), the Foxglove client (foxglove/) and the recordings' decoders (recordings/) sit on
# it, so recordings reads ROS messages without linking the rosbridge client. QtCore and
# QtWebSockets only, never QtWidgets.
gw_add_stage(transport
  USES core projection sensors
  SOURCES websocket_link.cpp live_source.cpp ros_messages.cpp
  LINKS Qt6::Core Qt6::WebSockets pcl_common opencv_core Eigen3::Eigen nlohmann_json::nlohmann_json)
