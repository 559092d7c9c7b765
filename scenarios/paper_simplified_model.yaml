# A 'simplified building model' (Gawel et al., Sec. IV-C discuss how far the
# as-built hall departs from its model): the same 30-run loop as
# paper_experiment.yaml with larger deviations between the model the stack sees
# and the world the simulator senses: the lateral reference walls shifted by
# centimetres and turned by a fraction of a degree, a task wall (B) leaning, a
# more inclined floor at C, and more unmodelled clutter. HAL measures against
# the model, so what the model gets wrong goes straight into the dots.
name: paper_simplified_model
description: The 30-run evaluation against a simplified model (walls off by centimetres, leaning wall, inclined floor)
seed: 2021
site: ../scenes/hall/site.yaml
duration_s: 5400.0
start: {x_m: 4.0, y_m: 3.0, yaw_deg: 90.0}
as_built:
  components:
    - {component: wall_east, material: brick, offset_m: [0.03, 0.0, 0.0], rotation_deg: [0.0, 0.0, 0.2]}
    - {component: wall_west, offset_m: [-0.02, 0.0, 0.0]}
    - {component: wall_B, offset_m: [0.0, 0.015, 0.0], rotation_deg: [0.4, 0.0, 0.0]}
    - {component: floor_C, rotation_deg: [0.6, 0.0, 0.0], pivot_m: [20.125, 7.9, 0.0], feather_m: 1.0, feather_edges: [x_min, y_min]}
  objects:
    - {name: pipe_A, shape: cylinder, radius_m: 0.06, length_m: 5.0, position_m: [3.0, 0.25, 2.6], rotation_deg: [0, 90, 0], material: metal}
    - {name: pipe_B, shape: cylinder, radius_m: 0.05, length_m: 6.0, position_m: [12.5, 15.7, 2.8], rotation_deg: [0, 90, 0], material: metal}
    - {name: clutter_1, shape: box, size_m: [0.6, 0.4, 0.5], position_m: [9.5, 6.5, 0.25], material: cardboard}
    - {name: clutter_2, shape: box, size_m: [0.8, 0.6, 0.9], position_m: [15.0, 12.5, 0.45], material: cardboard}
    - {name: clutter_3, shape: box, size_m: [1.0, 0.5, 0.7], position_m: [5.0, 9.0, 0.35], material: wood}
    - {name: duct_C, shape: box, size_m: [4.0, 0.3, 0.3], position_m: [19.0, 7.7, 2.7], material: metal}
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
  group: simplified_model
record:
  lidar_every_n_scans: 0
  imu: false
render: {enabled: true}
