# The live Foxglove view (logging/live): the protocol's bytes, the server with a
# raw WebSocket client (tests/rosbridge/ws_client.hpp), and the protocol's own
# client from npm against a real `waco run --live` (node/).
waco_test(test_live
  SOURCES live/protocol_test.cpp live/server_test.cpp
  DEPS waco_live waco_mcap waco_rosbridge_websocketpp waco_test_support)

# The protocol's own client (npm @foxglove/ws-protocol) against a real `waco run
# --live` of e2e_short, then the same run without --live: results equal. Needs
# node >= 20 and npm (npm ci into tests/live/node the first time); fails without.
add_test(NAME live.foxglove_client
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/live/run_live_client.sh $<TARGET_FILE:waco>
          ${WACO_SOURCE_DIR}/scenarios/e2e_short.yaml)
set_tests_properties(live.foxglove_client PROPERTIES TIMEOUT 1200 LABELS live)
