# Fault scenario (issue #23): a device link lost for good, in the lockstep
# twin. e2e_short's mission; at 20 s, during the approach to wall A with base
# and arm moving together, the arm's joint states stop arriving for good
# (sim.sensors.arm_state.dropouts_s up to the end of the run: the arm bridge's
# link is gone). The simulated robot reports the arm stale after
# sim.stale_after.arm_s (0.05 s); the manager's device-health policy stops the
# base, holds the arm where it was last seen, fails the task and ends the
# mission (status device_lost, exit code 3; docs/faults.md). The hil variants
# of a lost link (--hil-cut, --hil-crash-at) are scenario.hil_*.
name: fault_device_lost
description: The arm's link falls silent for good during the approach; stale, safe stop, mission ended (device_lost)
seed: 5
site: ../scenes/hall/site.yaml
duration_s: 40.0
start: {x_m: 3.0, y_m: 3.0, yaw_deg: 180.0}
sim:
  sensors:
    arm_state:
      dropouts_s: [[20.0, 40.0]]
stack:
  estimator: {}
tasks:
  - {id: A_row, type: mark, location: A, group: fault, pattern: {rows: 1, cols: 3, spacing_m: 0.05}}
record:
  lidar_every_n_scans: 0
  imu: false
render: {enabled: false}
