# Test support, above sim and the stack and below apps.
#   waco_test_support: the tests/ include path (support/paths.hpp, the sim-based
#     support/fixtures.hpp: a test using it links waco_sim itself).
#   waco_sim_fixtures: simulated inputs for the stack (VLP-16 sweeps of a drive,
#     ground truth as the base estimate), shared by tests, `waco bench planning`
#     and the runner's `stack.localization: truth`.
add_library(waco_test_support INTERFACE)
target_include_directories(waco_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/..)

waco_module(waco_sim_fixtures
  SOURCES src/sim_sweeps.cpp src/truth_estimate.cpp
  DEPS waco_sim waco_planning waco_localization waco_estimation waco_test_support)
