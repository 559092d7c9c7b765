# High-accuracy localization and marking at a stationary base (issue #4): the base
# stands in front of wall A with a LiDAR-grade error (3.9 cm) in its pose; the
# stack runs HAL (6 head poses x 3 laser sensors, +-1 mm noise) against the
# as-planned model, then places the paper's 3x3 dot pattern at 50 mm spacing.
name: hal_pattern
description: HAL at wall A from a 3.9 cm initial error, then the 3x3 pattern at 50 mm
seed: 11
site: ../scenes/hall/site.yaml
duration_s: 200.0
stack:
  initial_pose: {position_error_m: [0.03, -0.025, 0.0], yaw_error_rad: 0.0002}
stations:
  - name: A
    location: A
    base_distance_m: 0.9
    duration_s: 200.0
    jobs:
      - {type: hal, location: A}
      - {type: mark, location: A, rows: 3, cols: 3, spacing_m: 0.05}
      - {type: stow}
record:
  lidar_every_n_scans: 0
render: {width: 960, height: 720}
