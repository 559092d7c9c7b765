# Whole-body MPC (stack/mpc), paper Sec. III-D.2. Each cost term is
# Q = weight * diag(weights); `enabled: false` drops the term from the problem.
# Loaded by waco::mpc::LoadMpcParamsFile; unknown keys are errors; `*_rad` fields
# may be written as `*_deg`.
mpc:
  horizon_s: 1.0            # paper: T = 1 s
  dt_s: 0.05                # 20 stages
  iterations_per_cycle: 1   # real-time iteration
  integrator: rk2           # rk2 (midpoint unicycle) | euler
  default_joints_deg: [103.0, 163.0, 43.0, 265.0, 257.0, 288.0]   # x_j's arm part: Kinova home, j1 forward
  posture_joints_deg: [-10.2, 104.4, 83.4, 134.4, 143.4, 37.4]    # x_d: the marking posture (tool square to a wall 0.9 m ahead, 1 m up)
  terms:
    base_tracking:   {enabled: true, weight: 1.0, weights: [1, 1, 1, 1, 1, 1, 1, 1, 1]}    # Q_j = 1
    ee_tracking:     {enabled: true, weight: 1.0, weights: [1, 1, 1, 1, 1, 1]}             # Q_ee = 1
    default_posture: {enabled: true, weight: 0.01, weights: [0, 0, 0, 3, 10, 10, 0, 5, 0]} # Q_d
    input:           {enabled: true, weight: 1.0, weights: [1, 1, 1, 1, 1, 1, 1, 1]}       # R = 1
    ee_terminal:     {enabled: true, weight: 10.0, weights: [1, 1, 1, 1, 1, 1]}            # Q_ee,T = 10
    # Not in the paper: C_j at the end of the horizon (reduces the lag behind a moving base plan).
    base_terminal:   {enabled: false, weight: 10.0, weights: [1, 1, 1, 1, 1, 1, 1, 1, 1]}
  limits:
    barrier_mu: 0.01          # OCS2 relaxed log barrier
    barrier_delta: 0.001
    barrier_activation: 0.3   # acts only near a limit (half widths); 1.0e6: OCS2's everywhere-barrier
    joint_position_barrier: true
    input_barrier: true
    base_speed_max_mps: 0.5
    base_yaw_rate_max_radps: 0.8
    joint_velocity_scale: 1.0
    joint_position_margin_rad: 0.0
  reference:
    nominal_speed_mps: 0.2
    nominal_rate_radps: 0.5
  solver:
    max_line_search_steps: 10
    line_search_shrink: 0.5
    armijo: 0.0001
    regularization_init: 1.0e-6
    regularization_min: 1.0e-9
    regularization_max: 1.0e+6
    regularization_factor: 10.0
    convergence_rel_tol: 1.0e-7
    convergence_abs_tol: 1.0e-10
