# The whole-body MPC: cost terms, solver, limits, closed loop, the IPOPT reference.
waco_test(test_mpc
  SOURCES mpc/cost_terms_test.cpp mpc/solver_test.cpp mpc/approach_test.cpp
  DEPS waco_mpc waco_mpc_ipopt waco_sim waco_test_support)
