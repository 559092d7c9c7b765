# A live operator session on the hall: no tasks; the rosbridge endpoint on
# ws://127.0.0.1:9090 takes tasks and commands from a roslibjs / roslibpy
# console (docs/tasks_and_manager.md), the simulation runs in real time for an
# hour and publishes the robot's state and the tasks' status.
name: operator_console
description: Live operator session - tasks and commands over rosbridge, real time
seed: 7
site: ../scenes/hall/site.yaml
duration_s: 3600.0
start: {x_m: 4.0, y_m: 3.0, yaw_deg: 90.0}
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
sim:
  sensors:
    laser_distance:
      calibration_error:
        - {}
        - {rotation_deg: [0.0, 0.4, 0.0]}
        - {}
operator_link:
  server: {host: 127.0.0.1, port: 9090}
  pace_real_time_factor: 1.0
stop_when_done: false
record:
  lidar_every_n_scans: 0
  imu: false
render: {enabled: true}
