# Fault scenario (issue #23): an arm joint that stops following (a torque
# fault). e2e_short's mission; from 8 s, just after the approach to wall A has
# started shaping the arm, j1's actuator delivers no torque (sim.faults.arm_torque;
# j1 turns about the vertical, so the joint stops instead of falling). The
# manager's joint tracking watch (stack.manager.tracking_watch: the torque
# loop's reference more than 0.1 rad from the measurement for 0.25 s) declares
# an arm fault: base stopped, arm held in joint-position mode, the task failed
# with the joint and its error, the mission ended (status arm_fault, exit code
# 3), no dot, no contact (docs/faults.md).
name: fault_arm_torque
description: j1 stops following during the approach; arm fault, base stopped, arm held, no dot
seed: 5
site: ../scenes/hall/site.yaml
duration_s: 40.0
start: {x_m: 3.0, y_m: 3.0, yaw_deg: 180.0}
sim:
  faults:
    arm_torque: {joint: 0, from_s: 8.0, torque_scale: 0.0}
stack:
  estimator: {}
tasks:
  - {id: A_row, type: mark, location: A, group: fault, pattern: {rows: 1, cols: 3, spacing_m: 0.05}}
record:
  lidar_every_n_scans: 0
  imu: false
render: {enabled: false}
