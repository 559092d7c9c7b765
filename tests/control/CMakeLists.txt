# The whole-body motion controller; the MuJoCo comparisons and simulator runs use
# waco_sim, the end-to-end run with the MPC uses waco_mpc.
waco_test(test_control
  SOURCES control/arm_dynamics_test.cpp control/controllers_test.cpp control/whole_body_sim_test.cpp
  DEPS waco_control waco_mpc waco_sim waco_test_support)
