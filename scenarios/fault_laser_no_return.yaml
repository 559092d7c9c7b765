# Fault scenario (issue #23): every laser distance beam without return at a
# station. e2e_short's mission to wall A; from 30 s, before the base reaches
# its rest pose (about 35 s), the sensor head's three laser distance sensors
# answer every trigger with "no return" (sim.sensors.laser_distance.no_return_s:
# a blinded or dirty head; the readings still arrive, unlike a dropout). HAL
# gets no beam, refuses to correct the pose (too_few_beams), the station fails
# the task with that reason before any dot: no dot from an uncorrected pose,
# base at rest, arm held (status tasks_failed, exit code 3; docs/faults.md).
name: fault_laser_no_return
description: Every laser distance beam without return at the station; HAL refuses, the task fails, no dot
seed: 5
site: ../scenes/hall/site.yaml
duration_s: 90.0
start: {x_m: 3.0, y_m: 3.0, yaw_deg: 180.0}
as_built:
  components:
    - {component: wall_west, material: brick}
  objects:
    - {name: pipe_A, shape: cylinder, radius_m: 0.06, length_m: 5.0, position_m: [3.0, 0.25, 2.6], rotation_deg: [0, 90, 0], material: metal}
sim:
  sensors:
    laser_distance:
      no_return_s: [[30.0, 90.0]]
stack:
  estimator: {}
tasks:
  - {id: A_row, type: mark, location: A, group: fault, pattern: {rows: 1, cols: 3, spacing_m: 0.05}}
record:
  lidar_every_n_scans: 0
  imu: false
render: {enabled: false}
