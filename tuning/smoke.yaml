# The tiny tuning the tests run (ctest tune.smoke_local, tune.slurm_matches_local):
# two parameters of the whole-body MPC's approach on mpc_reach_wall (about 18 s
# simulated, 2-3 s of wall time per run), two seeds per evaluation, six
# evaluations, one validation seed. docs/tuning.md describes every field.
name: smoke
description: ee_terminal weight and alpha transition time on the MPC's reach of wall A
parameters:
  - {path: stack.mpc.terms.ee_terminal.weight, min: 2.0, max: 50.0, scale: log, initial: 10.0}
  - {path: stack.manager.motion.alpha_transition_s, min: 1.0, max: 4.0, scale: linear, initial: 2.0}
batch:
  scenarios:
    - {file: ../scenarios/mpc_reach_wall.yaml, overrides: ["duration_s=40.0"]}
  seeds: [1, 2]
objective:
  aggregate: mean
  terms:
    - {name: approach_time, figure: "task_status[*].t_end_s", reduce: max, weight: 1.0, scale: 10.0}
    - {name: tool_error, figure: "task_status[*].truth_at_end.ee_error_m", reduce: max, weight: 1.0, scale: 0.005}
    - {name: tool_angle_error, figure: "task_status[*].truth_at_end.ee_error_deg", reduce: max, weight: 0.5, scale: 1.0}
    - {name: joint_speed_ratio, figure: limits.joint_velocity_max_ratio, weight: 0.5, scale: 1.0}
optimizer: {algorithm: bobyqa, max_evaluations: 6, initial_step: 0.2}
validation: {seeds: [101]}
backend:
  workers: 2
  run_timeout_s: 300
  slurm: {time_limit: "00:05:00", retries: 1, poll_s: 0.5}
