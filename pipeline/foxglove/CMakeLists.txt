# foxglove: the Foxglove WebSocket protocol client (foxglove.websocket.v1 over Qt WebSockets) and
# the live frame source on it. It uses recordings: its cdr and ros1 messages are decoded by the
# recordings' codecs, its json ones by transport's. QtCore and QtWebSockets only, never QtWidgets.
gw_add_stage(foxglove
  USES core transport recordings
  SOURCES foxglove_protocol.cpp foxglove_client.cpp foxglove_source.cpp
  LINKS Qt6::Core Qt6::WebSockets nlohmann_json::nlohmann_json)
set_target_properties(gw_foxglove PROPERTIES AUTOMOC ON)
