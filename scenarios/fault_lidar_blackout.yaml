# Fault scenario (issue #23): a LiDAR blackout of 10 s while driving. From 8 s
# to 18 s every sweep arrives on time but without a single return (the window
# covered, dust): the link is alive, so no device stop; ICP has nothing to
# match. The estimator dead-reckons on IMU and wheel odometry (health
# "degraded", event lidar_no_pose); 2 m on (stack.estimator.health.
# dead_reckoning_lost_m) it reports itself lost (localization_lost) and the
# manager holds the base and the arm where they are, waiting up to
# estimator_grace_s (here 10 s, longer than the blackout) for the estimate to
# come back. The returns come back, ICP pulls the estimate in (lidar_pose_back,
# localization_recovered), the manager re-plans and the base reaches its goal.
# Expected ending: a stop then a recovery, status ok; the base stopped within
# a second of the loss (ground truth); the estimate's error bounded during the
# blackout (estimator.dropouts[0]) and small again after it; no collision.
name: fault_lidar_blackout
description: 10 s LiDAR blackout (sweeps without returns) while driving; dead reckoning, then recovery
seed: 31
site: ../scenes/hall/site.yaml
duration_s: 60.0
start: {x_m: 3.0, y_m: 1.6, yaw_deg: 0.0}
sim:
  sensors:
    lidar:
      blackouts_s: [[8.0, 18.0]]
stack:
  estimator: {}
  manager: {estimator_grace_s: 10.0}
goals:
  - {x_m: 16.0, y_m: 1.6, yaw_rad: 0.0}
metrics:
  dropout_windows_s: [[8.0, 18.0]]
  recovery_time_s: 3.0
record:
  lidar_every_n_scans: 0
  imu: false
render: {enabled: false}
