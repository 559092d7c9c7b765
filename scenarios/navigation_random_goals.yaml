# Navigation acceptance (issue #5, scenario 1): 30 random free base poses across
# the hall, each at least 3 m from the previous one (so 30 start/goal pairs), in
# an as-built hall with clutter the model lacks. RRT* on the model-seeded map,
# updated by every de-skewed LiDAR sweep; the whole-body MPC tracks the base
# trajectory; the estimator localizes. Ground truth: every goal reached, no
# contact, and the base's minimum clearance (ray probe).
name: navigation_random_goals
description: 30 random start/goal pairs across the hall with unmodelled clutter, estimator on
seed: 8
site: ../scenes/hall/site.yaml
duration_s: 1500.0
start: {x_m: 4.0, y_m: 3.0, yaw_deg: 0.0}
as_built:
  objects:
    - {name: clutter_1, shape: box, size_m: [0.6, 0.4, 0.5], position_m: [9.5, 6.5, 0.25], material: cardboard}
    - {name: clutter_2, shape: box, size_m: [0.8, 0.6, 0.9], position_m: [15.0, 12.5, 0.45], material: cardboard}
    - {name: pallet, shape: box, size_m: [1.2, 0.8, 0.15], position_m: [5.5, 13.0, 0.075], material: wood}
stack:
  estimator: {}
random_goals: {count: 30, min_distance_m: 3.0, min_clearance_m: 1.1}
record:
  lidar_every_n_scans: 0
  imu: false
render: {enabled: false}
