# Whole-body motion controller (stack/control), paper Sec. III-E. Loaded by
# waco::control::LoadControlParamsFile; unknown keys are errors.
control:
  arm_mode: torque                 # torque | position
  # The stack's model of the arm's reflected rotor inertias (kg m^2), j1..j6.
  arm_reflected_inertia_kgm2: [0.08, 0.08, 0.08, 0.02, 0.02, 0.02]
  base:
    ki_v_per_s: 2.0                # integral on the speed error (slip compensation)
    ki_omega_per_s: 4.0            # integral on the yaw-rate error
    max_integral_v_mps: 0.3
    max_integral_omega_radps: 2.0
    max_wheel_velocity_radps: 6.0  # drives.yaml wheels.max_velocity_radps
    idle_threshold: 1.0e-4
  arm:
    kp_Nm_per_rad: [150.0, 250.0, 150.0, 60.0, 60.0, 40.0]
    kd_Nms_per_rad: [12.0, 18.0, 10.0, 2.5, 2.5, 1.5]
    accel_filter_cutoff_hz: 8.0
    max_accel_radps2: 3.0          # slew limit of the velocity reference
    max_tracking_error_rad: 0.2
    torque_limit_scale: 1.0
