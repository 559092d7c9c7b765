# The mission's MPC and motion weights (issue #25, "The tuning this project
# ships"). What was run: see "Run" at the end of this comment.
#
# The batch: the paper's evaluation (scenarios/paper_experiment.yaml: random
# starts at A, B and C, the worker walking through the hall, HAL, one dot per
# location) cut to one run per location (experiment.runs=3: about 330 to 430 s
# simulated, about 64 s of wall time per run alone, 90 s beside other work).
# The starting point is the paper's weights: Q_ee = 1 identity, Q_ee,T = 10
# identity (not tuned), alpha 2 s, and no terminal base term (weight 0: the
# scenario's base_terminal term is on, so its weight is the parameter). The
# baseline `hand_tuned` is what paper_experiment.yaml runs today.
#
# Budget, for a 2-core machine shared with four other engineers (load 4 to
# 12, runs of 57 to 366 s of wall time): three parameters, two batch seeds,
# 8 evaluations (16 runs; BOBYQA's first model alone takes 2n+1 = 7, so this
# is its start probes and one model step, not a converged search), two
# validation seeds for each of initial, hand_tuned and best (6 runs; two, not
# three: with 2 workers a third seed costs a whole extra round per candidate):
# 22 runs. Started with 12 evaluations and 3 validation seeds, cut after the
# first evaluation took 6 min at load 12 (stopped and --resume'd). A first attempt (4 parameters, the terminal base term on a log
# scale from 0.1) was stopped after 5 evaluations: every one collided in at
# least one of its two runs (a base weight of 0.1 or 0.56 is as good as none:
# the base lags the plan and cuts corners), so the search could not have left
# the penalty region within this budget.
#
# Run (2026-12-22, 09:58 to 10:25 UTC, 26 min 50 s of wall time, a copy of
# the build's waco, 2 workers, load average 4 to 12 from the other engineers'
# builds and tests): 8 evaluations, 22 runs, 8 with a hard failure (7 in the
# search, all collisions at base_terminal.weight 0, i.e. the paper's cost;
# 1 in validation: hand_tuned, seed 101, a collision and a failed task).
# Best: evaluation 3, base_terminal.weight 5 (ee_tracking.weight 1, alpha
# 2 s), objective 13.17 (hand-tuned's values, evaluation 6: 13.70).
# Validation (seeds 101, 102; mean of each figure over the runs):
#                        paper (initial)  hand_tuned         tuned (best)
#   mission_time s       364.3            272.7 (1 aborted)  332.5
#   dot_error mm         2.31             2.30               2.12
#   joint speed ratio    0.985            0.981              0.988
#   base speed ratio     0.953            0.966              0.965
#   min clearance m      0.126            0.042              0.166
#   collisions (runs)    0 (0 of 2)       1.5 (1 of 2)       0 (0 of 2)
#   limit violations     0                0                  0
# hand_tuned's mean time is lower only because its seed-101 run collided and
# stopped at 205 s; on seed 102, which both completed: hand_tuned 340.2 s,
# 2.32 mm; tuned 325.3 s, 2.12 mm. Two validation seeds (six approaches) are
# a small sample: see tuning/mission_mpc.report.html.
name: mission_mpc
description: MPC and motion weights of the mission's approaches, from the paper's weights
parameters:
  - {path: stack.mpc.terms.ee_tracking.weight, min: 0.1, max: 10.0, scale: log, initial: 1.0}
  - {path: stack.mpc.terms.base_terminal.weight, min: 0.0, max: 20.0, scale: linear, initial: 0.0}
  - {path: stack.manager.motion.alpha_transition_s, min: 0.5, max: 4.0, scale: linear, initial: 2.0}
batch:
  scenarios:
    - file: ../scenarios/paper_experiment.yaml
      overrides:
        - "experiment.runs=3"
        - "render.enabled=false"
  seeds: [11, 12]
objective:
  aggregate: mean
  terms:
    # When the last task (the third approach and its dot) ended: the approach
    # times, with the drives between them (simulated s).
    - {name: mission_time, figure: "task_status[*].t_end_s", reduce: max, weight: 1.0, scale: 30.0}
    # Accuracy: each placed dot's error against its commanded position.
    - {name: dot_error_mm, figure: "tasks[*].abs_error_mm", reduce: mean, weight: 1.0, scale: 2.0}
    # Limit margin: the largest ratio to the joint and base speed limits.
    - {name: joint_speed_ratio, figure: limits.joint_velocity_max_ratio, weight: 0.5, scale: 1.0}
    - {name: base_speed_ratio, figure: limits.base_speed_max_ratio, weight: 0.5, scale: 1.0}
    # Reported, not weighed (weight 0): HAL's final base error, the closest
    # approach to the world, contacts and limit violations (the latter two
    # also count as hard failures).
    - {name: hal_final_error_m, figure: "task_status[*].hal.final_error_m", reduce: max, weight: 0.0, scale: 0.001}
    - {name: min_clearance_m, figure: navigation.min_clearance_m, reduce: min, weight: 0.0, scale: 0.1}
    - {name: collisions, figure: navigation.collisions, weight: 0.0, scale: 1.0}
    - {name: limit_violations, figure: limits.violations, weight: 0.0, scale: 1.0}
optimizer: {algorithm: bobyqa, max_evaluations: 8, initial_step: 0.25}
validation: {seeds: [101, 102]}
# Compared with the initial (paper's) and the best values on the validation
# seeds. hand_tuned: scenarios/paper_experiment.yaml as it runs today (with
# stack/mpc/config/mpc.yaml): Q_ee = 1 identity, Q_ee,T = 10 identity, the
# terminal base term on with weight 10 (its weights [1,1,1,0,...] and the
# planner's v_max 0.48 m/s come from the scenario itself, for every candidate),
# alpha 2 s (the manager's default).
baselines:
  - name: hand_tuned
    values:
      stack.mpc.terms.ee_tracking.weight: 1.0
      stack.mpc.terms.base_terminal.weight: 10.0
      stack.manager.motion.alpha_transition_s: 2.0
backend:
  workers: 2
  run_timeout_s: 900
  slurm: {time_limit: "00:20:00", retries: 2}
