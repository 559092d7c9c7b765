# Drive properties of Waco that a URDF cannot hold. Read by the simulator (actuator
# and firmware emulation) and, for the reflected rotor inertia, by the stack's
# inverse dynamics. See docs/robot_model.md for the sources of these numbers.
wheels:
  max_velocity_radps: 6.0          # ~1 m/s at the 0.165 m tyre radius
  max_torque_Nm: 30.0              # per wheel, after the gearbox
  velocity_kp_Nm_per_radps: 20.0   # base motor controller: PI wheel-velocity loop
  velocity_ki_Nm_per_rad: 200.0
  reflected_inertia_kgm2: 0.10     # motor rotor through the gearbox
  tyre_friction: 0.9               # rubber on concrete (sliding)
  tyre_rolling_friction_m: 0.002
arm:
  reflected_inertia_kgm2: [0.08, 0.08, 0.08, 0.02, 0.02, 0.02]  # Kinova K-75 / K-58 rotors x 160^2
  joint_friction_Nm: [0.4, 0.6, 0.4, 0.15, 0.15, 0.15]          # Coulomb, unmodelled by the stack
  joint_damping_Nms_per_rad: [0.3, 0.3, 0.3, 0.1, 0.1, 0.1]     # viscous, unmodelled by the stack
  # The arm's internal joint-position controller (firmware emulation), gravity
  # compensated: tau = kp e + kd de + ki int(e) + g(q).
  position_kp_Nm_per_rad: [600.0, 800.0, 500.0, 80.0, 80.0, 40.0]
  position_kd_Nms_per_rad: [40.0, 50.0, 30.0, 4.0, 4.0, 2.0]
  position_ki_Nm_per_rads: [1200.0, 1600.0, 1000.0, 160.0, 160.0, 80.0]
marker:
  spring_stiffness_N_per_m: 400.0
  spring_damping_Ns_per_m: 4.0
  dot_threshold_m: 0.001           # compression at which the marker leaves a dot
