# The paper's largest error source, reproduced and removed (issue #4): a 0.4 deg
# rotational calibration error of the lateral laser sensor (lds_1), HAL against
# lateral reference walls 1.7 m (A), 11.5 m (B) and 4 m (C) away. The HAL scan
# is yawed 20 deg off square-on (the paper's set-up evidently had such a mean
# incidence: with our default symmetric poses the error cancels to first order),
# so the error grows with the distance. The paper does not state its head's
# error; about 0.4 deg at 20 deg incidence is what its Table I implies (B:
# 32.9 mm, mostly lateral, at 11.5 m; see docs/hal.md). Then the head
# calibrates itself at the corner of wall A, wall west and the floor, and the
# same stations run again. The calibration it writes is committed as
# scenarios/calibration/head_lds1_0p4deg.yaml.
name: hal_calibration_distances
description: 0.4 deg lateral-sensor error at 1.7 / 4 / 11.5 m reference distances, before and after self-calibration
seed: 5
site: ../scenes/hall/site.yaml
duration_s: 1200.0
sim:
  sensors:
    laser_distance:
      calibration_error:
        - {}
        - {rotation_deg: [0.0, 0.4, 0.0]}
        - {}
stack:
  initial_pose: {position_error_m: [0.025, 0.03, 0.0], yaw_error_rad: 0.0002}
  station:
    hal_poses: {yaw_offset_deg: 20.0}
    calibration_poses: 90
stations:
  - {name: A_before, location: A, group: before_calibration, use_calibration: false,
     jobs: [{type: hal, location: A}, {type: mark, location: A, rows: 1, cols: 3}, {type: stow}]}
  - {name: B_before, location: B, group: before_calibration, use_calibration: false,
     jobs: [{type: hal, location: B}, {type: mark, location: B, rows: 1, cols: 3}, {type: stow}]}
  - {name: C_before, location: C, group: before_calibration, use_calibration: false,
     jobs: [{type: hal, location: C}, {type: mark, location: C, rows: 1, cols: 3}, {type: stow}]}
  - {name: calibrate, location: A, duration_s: 500.0, jobs: [{type: calibrate, location: A}, {type: stow}]}
  - {name: A_after, location: A, group: after_calibration,
     jobs: [{type: hal, location: A}, {type: mark, location: A, rows: 1, cols: 3}, {type: stow}]}
  - {name: B_after, location: B, group: after_calibration,
     jobs: [{type: hal, location: B}, {type: mark, location: B, rows: 1, cols: 3}, {type: stow}]}
  - {name: C_after, location: C, group: after_calibration,
     jobs: [{type: hal, location: C}, {type: mark, location: C, rows: 1, cols: 3}, {type: stow}]}
record:
  lidar_every_n_scans: 0
  imu: false
render: {enabled: false}
