# Fault scenario (issue #23): IMU spikes and saturation while driving. From 4 s
# to 24 s each IMU sample is hit with probability 0.02 by a spike (3 rad/s on
# one gyro axis, 40 m/s^2 on one accelerometer axis, signs and axes drawn from
# the IMU's seeded stream); from 12.0 s to 12.4 s a blow drives the gyro's z
# and the accelerometer's z past the MTi-100's range (+-450 deg/s, +-20 g),
# where the readings clip. The estimator's gate rejects every spike and every
# saturated sample (estimator.health.imu_*_rejected; events imu_spike,
# imu_saturated), bridges them from their neighbours, and the base reaches its
# goal. Expected ending: a recovery, status ok, the estimate's error within a
# few millimetres throughout; no collision.
name: fault_imu_spikes
description: IMU spikes (20 s) and a 0.4 s saturation while driving; rejected, recovery
seed: 32
site: ../scenes/hall/site.yaml
duration_s: 60.0
start: {x_m: 3.0, y_m: 1.6, yaw_deg: 0.0}
sim:
  sensors:
    imu:
      spike_windows_s: [[4.0, 24.0]]
      spike_probability: 0.02
      spike_gyro_radps: 3.0
      spike_accel_mps2: 40.0
      saturation_windows_s: [[12.0, 12.4]]
      saturation_gyro_radps: [0.0, 0.0, 10.0]
      saturation_accel_mps2: [0.0, 0.0, 250.0]
stack:
  estimator: {}
goals:
  - {x_m: 16.0, y_m: 1.6, yaw_rad: 0.0}
metrics:
  dropout_windows_s: [[4.0, 24.0]]
  recovery_time_s: 3.0
record:
  lidar_every_n_scans: 0
render: {enabled: false}
