# Fault scenario (issue #23): the operator's emergency stop while driving.
# e2e_short's mission (from 2.5 m away to wall A, three dots); at 5 s, with the
# base at cruising speed on its way, the operator presses the emergency stop.
# The manager stops the base and holds the arm in that cycle, skips the task
# with the reason and ends the mission: status estop (exit code 3), no dot, no
# contact. results.json `faults` measures from ground truth how long the base
# and the arm took to come to rest (docs/faults.md).
name: fault_estop
description: Emergency stop while driving; base stopped, arm held, mission ended (estop)
seed: 5
site: ../scenes/hall/site.yaml
duration_s: 30.0
start: {x_m: 3.0, y_m: 3.0, yaw_deg: 180.0}
stack:
  estimator: {}
tasks:
  - {id: A_row, type: mark, location: A, group: fault, pattern: {rows: 1, cols: 3, spacing_m: 0.05}}
operator:
  - {t_s: 5.0, command: estop}
record:
  lidar_every_n_scans: 0
  imu: false
render: {enabled: false}
