# The replay of a recorded run through hal_iface: ReplayRobot, and the run's
# own facts recorded for it (run_info). `waco replay` (apps/runner replay.cpp)
# streams a run.mcap into it.
waco_module(waco_replay
  SOURCES src/replay_robot.cpp src/run_info.cpp
  DEPS waco_hal_iface waco_mcap
  PRIVATE_DEPS waco_foxglove)
