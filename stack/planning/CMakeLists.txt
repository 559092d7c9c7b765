# Base navigation (paper Sec. III-D.1): OctoMap occupancy map seeded from the
# building model and updated by LiDAR, footprint validity checks, OMPL RRT* in
# SE(2), time parameterization, re-planning, a small path follower.
waco_module(waco_planning
  SOURCES src/door_passage.cpp src/footprint.cpp src/obstacle_grid.cpp src/occupancy_map.cpp src/planner.cpp src/trajectory.cpp
          src/path_follower.cpp src/navigator.cpp src/bench.cpp
  DEPS waco_common waco_concurrency octomap ${OMPL_LIBRARIES} nlohmann_json::nlohmann_json
  PRIVATE_DEPS)
target_include_directories(waco_planning SYSTEM PUBLIC ${OMPL_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
