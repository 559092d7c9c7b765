# End to end in ctest (issue #7): the whole stack on hal_iface alone. From 2.5 m
# away the manager plans the base path (RRT* on the model-seeded, LiDAR-updated
# map), the MPC drives base and arm together to the rest state in front of wall
# A, HAL refines the base position against the model with the laser head, the
# arm marks three dots of the paper's 50 mm pattern in joint-position mode and
# retracts. The estimator (IMU + odometry + ICP) localizes throughout; ground
# truth scores the dots on the as-built wall.
name: e2e_short
description: Navigate, approach, HAL, mark three dots at A, retract (estimator on)
seed: 5
site: ../scenes/hall/site.yaml
duration_s: 240.0
start: {x_m: 3.0, y_m: 3.0, yaw_deg: 180.0}
as_built:
  components:
    # Rough brick at A's lateral reference. The paper's brick references are
    # B's and C's (A's is concrete); here A's, so that a short test runs HAL on brick.
    - {component: wall_west, material: brick}
  objects:
    - {name: pipe_A, shape: cylinder, radius_m: 0.06, length_m: 5.0, position_m: [3.0, 0.25, 2.6], rotation_deg: [0, 90, 0], material: metal}
stack:
  estimator: {}
tasks:
  - {id: A_row, type: mark, location: A, group: e2e, pattern: {rows: 1, cols: 3, spacing_m: 0.05}}
record:
  lidar_every_n_scans: 0
render: {enabled: true}
