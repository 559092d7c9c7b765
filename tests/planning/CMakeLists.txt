# Base navigation: map, validity checks, planner, trajectories, re-planning,
# the follower in simulation, and the benchmark helper.
waco_test(test_planning
  SOURCES planning/footprint_test.cpp planning/obstacle_grid_test.cpp planning/occupancy_map_test.cpp
          planning/planner_test.cpp planning/trajectory_test.cpp planning/navigator_test.cpp
          planning/sim_navigation_test.cpp planning/bench_test.cpp planning/door_passage_test.cpp
          planning/ray_walk_test.cpp
  DEPS waco_planning waco_localization waco_sim waco_sim_fixtures waco_test_support)
