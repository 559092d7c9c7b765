# The paper's evaluation (Gawel et al., Sec. IV, Table I) in the twin, fully
# autonomous: 30 runs looping A -> B -> C. Each run leaves to a random free pose
# 3 to 6 m from the next location (the random start), navigates back (RRT* on the
# model-seeded, LiDAR-updated map), approaches with the whole-body MPC, refines
# the base by HAL against the model, places one dot of that location's 3x3
# pattern at 50 mm, stows. Ten dots per location (the pattern's nine, then the
# first again), as the paper's ten runs per location.
#
# As built, like the paper's hall: rough brick instead of concrete at the
# lateral reference of B and C (wall_east), concrete at A's (wall_west); a
# 0.3 deg inclined floor at C that the model lacks, unmodelled pipes, clutter,
# and a worker walking across the hall into the robot's paths. The simulated head has
# the paper's kind of calibration error (0.4 deg on the lateral sensor); the
# stack uses the head's self-calibration (scenarios/calibration/, made by the
# twin in hal_calibration_distances). See paper_conditions.yaml for the run
# without it, and paper_simplified_model.yaml for larger model deviations.
name: paper_experiment
description: The paper's 30-run evaluation at A, B and C (3x3 at 50 mm), estimator on, self-calibrated head
seed: 2021
site: ../scenes/hall/site.yaml
duration_s: 5400.0
start: {x_m: 4.0, y_m: 3.0, yaw_deg: 90.0}
as_built:
  components:
    - {component: wall_east, material: brick}
    - {component: floor_C, rotation_deg: [0.3, 0.0, 0.0], pivot_m: [20.125, 7.9, 0.0], feather_m: 1.0, feather_edges: [x_min, y_min]}
  objects:
    - {name: pipe_A, shape: cylinder, radius_m: 0.06, length_m: 5.0, position_m: [3.0, 0.25, 2.6], rotation_deg: [0, 90, 0], material: metal}
    - {name: pipe_B, shape: cylinder, radius_m: 0.05, length_m: 6.0, position_m: [12.5, 15.7, 2.8], rotation_deg: [0, 90, 0], material: metal}
    - {name: clutter_1, shape: box, size_m: [0.6, 0.4, 0.5], position_m: [9.5, 6.5, 0.25], material: cardboard}
    - {name: clutter_2, shape: box, size_m: [0.8, 0.6, 0.9], position_m: [15.0, 12.5, 0.45], material: cardboard}
  dynamic_obstacles:
    - name: worker
      size_m: [0.5, 0.4, 1.8]
      path:
        - {t_s: 0.0, x_m: 10.0, y_m: 1.5}
        - {t_s: 120.0, x_m: 10.0, y_m: 14.0}
        - {t_s: 240.0, x_m: 10.0, y_m: 1.5}
        - {t_s: 5400.0, x_m: 10.0, y_m: 1.5}
sim:
  sensors:
    laser_distance:
      calibration_error:
        - {}
        - {rotation_deg: [0.0, 0.4, 0.0]}
        - {}
stack:
  estimator: {}
  # Not in the paper's cost: a terminal base term, so that the base does not lag
  # a drive by speed x horizon and turn early at a corner (docs/mpc_control.md,
  # "Corners after long drives"). On the base's states only: with the arm's in
  # it, the arm overshot its velocity limit once per run at the approach. The
  # arm's full velocity limits, as mpc.yaml (the arm controller's velocity guard
  # keeps a joint commanded at its limit within it).
  mpc:
    terms:
      base_terminal: {enabled: true, weights: [1, 1, 1, 0, 0, 0, 0, 0, 0]}
  # The base plan cruises 4% under the MPC's 0.5 m/s base speed limit: with the
  # terminal base term the MPC tracks the plan closely, and the base's true speed
  # ripples about 1% around its command (wheel-floor contact), which took it up
  # to 1.1% over the limit in a plan at the limit itself (docs/mpc_control.md).
  manager:
    navigation: {planner: {limits: {v_max_mps: 0.48}}}
  calibration_file: calibration/head_lds1_0p4deg.yaml
experiment:
  locations: [A, B, C]
  runs: 30
  pattern: {rows: 3, cols: 3, spacing_m: 0.05}
  leave_distance_m: [3.0, 6.0]
  group: twin
record:
  lidar_every_n_scans: 0
  imu: false
render: {enabled: true}
