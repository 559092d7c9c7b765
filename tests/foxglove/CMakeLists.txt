# The Foxglove and waco message codecs (logging/foxglove): exact round trips,
# bad input refused naming the field.
waco_test(test_foxglove
  SOURCES foxglove/json_schema_test.cpp foxglove/hal_messages_test.cpp foxglove/stack_messages_test.cpp
  DEPS waco_foxglove waco_common)
# A real run's log (issue #24): the run.mcap of scenario.e2e_short.run (its
# fixture: the run is not repeated) read by the MCAP TypeScript reader
# (tests/mcap/node/validate.mjs) with the counts results.json recorded, and
# topic by topic as Foxglove reads it (foxglove/check_topics.mjs, the topics
# of foxglove/e2e_short_topics.json). Needs node >= 18 and npm (npm ci in
# tests/mcap/node the first time); fails, not skips, without them.
add_test(NAME scenario.e2e_short.mcap
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/run_mcap_check.sh ${CMAKE_BINARY_DIR}/test_out/e2e_short
          ${CMAKE_CURRENT_SOURCE_DIR}/mcap/node ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/e2e_short_topics.json
          ${CMAKE_BINARY_DIR}/test_out/e2e_short_mcap)
set_tests_properties(scenario.e2e_short.mcap PROPERTIES FIXTURES_REQUIRED e2e_short_run TIMEOUT 300
                     RESOURCE_LOCK mcap_node_client)
