# Fault scenario (issue #23): the process killed mid-run. e2e_short's mission,
# run by tests/cli/interrupt.sh, which sends SIGTERM 4 s of wall time after the
# start (about 10-30 s simulated, depending on the machine's load: driving or
# approaching). The run stops the robot at the next cycle (the manager's
# Interrupt: base stopped, arm held, the task skipped), watches it stand for
# 1.5 s simulated, writes its results with status interrupted and exits with
# code 3; scenario.fault_killed.check then checks those results against
# scenarios/reference/fault_killed.json (docs/faults.md). The kill's simulated
# time depends on the wall clock, so the reference holds bounds, no values.
name: fault_killed
description: SIGTERM mid-mission; the robot stopped and held, results written (interrupted)
seed: 5
site: ../scenes/hall/site.yaml
duration_s: 240.0
start: {x_m: 3.0, y_m: 3.0, yaw_deg: 180.0}
stack:
  estimator: {}
tasks:
  - {id: A_row, type: mark, location: A, group: fault, pattern: {rows: 1, cols: 3, spacing_m: 0.05}}
record:
  lidar_every_n_scans: 0
  imu: false
render: {enabled: false}
