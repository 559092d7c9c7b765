# ReplayRobot (recorded reads delivered at their read times, commands kept) and
# the run facts a log carries for its replay.
waco_test(test_replay
  SOURCES replay/replay_robot_test.cpp replay/run_info_test.cpp
  DEPS waco_replay waco_foxglove)

# A twin run's estimate, replayed from its run.mcap, bit for bit (issue #24);
# a truncated log replays its complete chunks, a corrupted one is refused.
add_test(NAME replay.reproduces_e2e_short_estimate
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/replay/replay_reproduces.sh $<TARGET_FILE:waco>
          ${CMAKE_BINARY_DIR}/test_out/replay_e2e_short ${WACO_SOURCE_DIR}/scenarios/e2e_short.yaml)
set_tests_properties(replay.reproduces_e2e_short_estimate PROPERTIES TIMEOUT 600 LABELS replay)
