# The rosbridge endpoint: protocol tests with a raw WebSocket client, and real
# Node.js clients (roslib, ws) against the operator API and its refusals.
waco_test(test_rosbridge
  SOURCES rosbridge/server_test.cpp
  DEPS waco_rosbridge waco_rosbridge_websocketpp waco_test_support)

add_executable(rosbridge_e2e_server rosbridge/e2e_server.cpp)
target_link_libraries(rosbridge_e2e_server PRIVATE waco_rosbridge)
target_compile_options(rosbridge_e2e_server PRIVATE -Wall -Wextra -Wno-unused-parameter)
# Needs node >= 20 and npm; installs tests/rosbridge/client/node_modules from the
# committed package-lock.json the first time (npm ci). Fails, not skips, without them.
add_test(NAME rosbridge.roslib_client
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/rosbridge/run_node_client.sh
          $<TARGET_FILE:rosbridge_e2e_server> ${CMAKE_CURRENT_SOURCE_DIR}/rosbridge/client)
set_tests_properties(rosbridge.roslib_client PROPERTIES TIMEOUT 180 LABELS rosbridge)
# The same clients (roslib and raw 'ws') against a server with a token, an
# origin allow-list and small limits: every refusal the endpoint makes.
add_test(NAME rosbridge.node_security
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/rosbridge/run_node_client.sh
          $<TARGET_FILE:rosbridge_e2e_server> ${CMAKE_CURRENT_SOURCE_DIR}/rosbridge/client security)
# Both may run npm ci into the same folder on a fresh checkout: never at once.
set_tests_properties(rosbridge.node_security PROPERTIES TIMEOUT 180 LABELS rosbridge)
set_tests_properties(rosbridge.roslib_client rosbridge.node_security PROPERTIES RESOURCE_LOCK rosbridge_node_client)
