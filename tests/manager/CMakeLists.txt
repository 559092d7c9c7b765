# The manager's state machine: the nominal sequence of a task (one case on the
# simulator, as apps/runner drives it), every failure path, operator commands,
# task-status transitions; WholeBodyMotion's reach statuses. Most cases run on
# hal::MockRobot with a fake estimator.
waco_test(test_manager
  SOURCES manager/manager_test.cpp manager/station_executor_test.cpp
  DEPS waco_manager waco_sim waco_sim_fixtures waco_test_support)
