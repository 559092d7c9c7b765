# The rosbridge v2 endpoint: WebSocket + JSON for roslibjs / roslibpy operator consoles.
# websocketpp runs on standalone asio with the C++11 standard library (no Boost).
find_package(websocketpp REQUIRED CONFIG)   # 0.8.2 on Debian 12 (its version file demands an exact match)
find_path(WACO_ASIO_INCLUDE_DIR asio.hpp REQUIRED)
add_library(waco_rosbridge_websocketpp INTERFACE)
target_include_directories(waco_rosbridge_websocketpp SYSTEM INTERFACE ${WACO_ASIO_INCLUDE_DIR} ${WEBSOCKETPP_INCLUDE_DIR})
target_compile_definitions(waco_rosbridge_websocketpp INTERFACE ASIO_STANDALONE _WEBSOCKETPP_CPP11_STL_)
target_link_libraries(waco_rosbridge_websocketpp INTERFACE Threads::Threads)

waco_module(waco_rosbridge
  SOURCES src/server.cpp src/ops.cpp src/publishing.cpp src/protocol.cpp src/registry.cpp src/request_queue.cpp
          src/operator_api.cpp src/params.cpp src/auth.cpp
  DEPS nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE_DEPS waco_rosbridge_websocketpp waco_common)
