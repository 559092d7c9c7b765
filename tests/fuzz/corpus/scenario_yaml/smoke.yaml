# Smoke scenario: a short run that exercises every sensor and the scripted driver
# in the shipped hall, with as-built deviations of every kind. Under a minute of
# wall time.
name: smoke
description: Drive, turn, stop, move the arm, read the laser head, touch wall A with the marker, retract.
seed: 42
site: ../scenes/hall/site.yaml
duration_s: 38.0
start: {x_m: 1.7, y_m: 1.55, yaw_deg: -90.0}
as_built:
  components:
    - {component: floor_C, rotation_deg: [0.3, 0.0, 0.0], pivot_m: [20.125, 7.9, 0.0], feather_m: 1.0, feather_edges: [x_min, y_min]}          # inclined floor the model lacks
    - {component: wall_east, material: brick, offset_m: [0.02, 0.0, 0.0]}
  objects:
    - {name: pipe_A, shape: cylinder, radius_m: 0.06, length_m: 5.0, position_m: [3.0, 0.25, 2.6], rotation_deg: [0, 90, 0], material: metal}
    - {name: clutter_box, shape: box, size_m: [0.6, 0.4, 0.5], position_m: [4.0, 2.5, 0.25], material: cardboard}
  dynamic_obstacles:
    - name: worker
      size_m: [0.5, 0.4, 1.8]
      path:
        - {t_s: 0.0, x_m: 6.0, y_m: 1.5}
        - {t_s: 15.0, x_m: 6.0, y_m: 6.0}
sim:
  sensors:
    lidar:
      dropouts_s: [[12.0, 13.0]]
driver:
  - {action: stop, duration_s: 0.5}
  - {action: drive, v_mps: -0.3, duration_s: 2.0}
  - {action: turn, omega_radps: 0.6, duration_s: 3.0}
  - {action: turn, omega_radps: -0.6, duration_s: 3.0}
  - {action: drive, v_mps: 0.3, duration_s: 2.0}
  - {action: stop, duration_s: 0.5}
  - {action: arm, q_deg: [-10.3, 94.1, 82.4, 145.6, 126.7, 130.6], duration_s: 6.0}
  - {action: lds, count: 5, trigger_hz: 10}
  - {action: touch, v_mps: 0.06, stop_range_m: 0.075, trigger_hz: 20, timeout_s: 15}
  - {action: stop, duration_s: 1.0}
  - {action: drive, v_mps: -0.1, duration_s: 1.5}
  - {action: arm, q_deg: [103, 163, 43, 265, 257, 288], duration_s: 4.0}
record:
  lidar_every_n_scans: 20
  ground_truth_rate_hz: 50
render: {width: 960, height: 720}
