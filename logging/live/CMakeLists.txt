# The live view (docs/logs.md): a Foxglove WebSocket (foxglove.websocket.v1)
# server that is one more mcap::MessageSink on the run's Bus. websocketpp on
# standalone asio, built as the rosbridge endpoint builds it (its interface target).
waco_module(waco_live
  SOURCES src/protocol.cpp src/server.cpp src/streaming.cpp
  DEPS waco_mcap nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE_DEPS waco_rosbridge_websocketpp waco_rosbridge waco_common)
