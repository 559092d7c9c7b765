# Whole-body MPC acceptance (issue #6): the tool to a pose in front of wall A,
# from a base pose 2 m from the target. The manager plans the base path to the
# MPC's rest state for that pose (RRT* on the model-seeded map); the MPC tracks
# the navigator's base trajectory (alpha = 0), shapes the arm on the last metre
# and switches to end-effector tracking (alpha -> 1) before the base stops; the
# controller turns the MPC's inputs into wheel velocities (feed-forward + slip
# integral) and arm torques (inverse dynamics + feedback). The estimator
# (IMU + odometry + ICP) supplies the base pose. Ground truth measures the tool.
name: mpc_reach_wall
description: MPC + controller + estimator bring the tool from 2 m to a pose in front of wall A
seed: 21
site: ../scenes/hall/site.yaml
duration_s: 90.0
start: {x_m: 2.0, y_m: 2.0, yaw_deg: -90.0}
stack:
  estimator: {}
  mpc:
    terms:
      # Tuned, not the paper's: the orientation residual is sin(angle / 2), so
      # with Q_ee = 1 a degree weighs like 0.09 mm^2 and the last degree takes
      # tens of seconds; 4 makes an angle in radians weigh like metres.
      ee_tracking: {weights: [1, 1, 1, 4, 4, 4]}
      ee_terminal: {weights: [1, 1, 1, 4, 4, 4]}
      # Not in the paper: C_j at the end of the horizon, so that the base gets
      # to the end of its plan instead of lagging it (see stack/mpc/README.md).
      base_terminal: {enabled: true}
tasks:
  - {id: reach_A, type: reach, location: A, hal: false}
record:
  lidar_every_n_scans: 0
render: {enabled: false}
