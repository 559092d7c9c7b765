# Fault scenario (issue #23): one wheel encoder stuck while driving. From 8 s
# the rear-left wheel's encoder (hal index 2) reports the same count for good
# while the wheel turns. The estimator's odometry check sees it stand while the
# front-left wheel turns, leaves it out at once and declares it stuck after
# three keyframe intervals (event wheel_stuck; health "degraded" to the end);
# the left side's travel comes from the front-left wheel alone. Expected ending:
# a recovery, status ok, the goal reached, the estimate's error bounded; no
# collision.
name: fault_encoder_stuck
description: rear-left wheel encoder stuck from 8 s while driving; detected, left out of odometry, recovery
seed: 33
site: ../scenes/hall/site.yaml
duration_s: 60.0
start: {x_m: 3.0, y_m: 1.6, yaw_deg: 0.0}
sim:
  sensors:
    wheel_encoders:
      stuck_wheel: 2
      stuck_from_s: 8.0
stack:
  estimator: {}
goals:
  - {x_m: 16.0, y_m: 1.6, yaw_rad: 0.0}
metrics:
  dropout_windows_s: [[8.0, 60.0]]
  recovery_time_s: 3.0
record:
  lidar_every_n_scans: 0
  imu: false
render: {enabled: false}
