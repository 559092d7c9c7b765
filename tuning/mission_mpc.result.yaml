# waco tune /work/main/tuning/mission_mpc.yaml: the best of 8 evaluations (evaluation 3), objective 13.1727
# Use: waco run SCENARIO --set-file best.override.yaml (docs/tuning.md); the batch's own overrides
# are not in this file.
"stack.mpc.terms.ee_tracking.weight": 1.0
"stack.mpc.terms.base_terminal.weight": 5.0
"stack.manager.motion.alpha_transition_s": 2.0
