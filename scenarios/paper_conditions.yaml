# The paper's conditions (Gawel et al., Sec. IV-C): the same 30-run loop as
# paper_experiment.yaml, but with the paper's HAL as published:
# - the stack does NOT know the head's 0.4 deg rotational calibration error of
#   the lateral laser sensor (no self-calibration, nominal extrinsics). The paper
#   does not state its error; about 0.4 deg is what its Table I implies at the
#   20 deg incidence below (B: 32.9 mm at 11.5 m, mostly lateral, is 2.9 mm per
#   metre; tan(20 deg) x 0.4 deg is 2.5 mm per metre; docs/hal.md);
# - HAL scans with the paper's mean incidence on the lateral wall (poses yawed
#   20 deg off square-on: with symmetric poses the rotation error cancels to
#   first order);
# - HAL is the paper's Algorithm 1 alone (`hal_uses_prior: false`): the model's
#   surfaces are taken as exact, with no estimator prior to split an as-built
#   deviation or a biased beam between the base and the surface.
# The lateral error then grows with the distance to the lateral reference wall
# (A 1.7 m best, C 4 m and B 11.5 m worse): the pattern of the paper's Table I.
# C's inclined floor, which the model lacks, adds only about -1 mm vertically:
# where HAL's floor beam lands it is close to the model (the paper's C had a
# large vertical error).
name: paper_conditions
description: The 30-run evaluation under the paper's conditions (uncalibrated 0.4 deg lateral sensor, far reference walls)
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
    station:
      hal_poses: {yaw_offset_deg: 20.0}
      hal_uses_prior: false
experiment:
  locations: [A, B, C]
  runs: 30
  pattern: {rows: 3, cols: 3, spacing_m: 0.05}
  leave_distance_m: [3.0, 6.0]
  group: paper_conditions
record:
  lidar_every_n_scans: 0
  imu: false
render: {enabled: true}
