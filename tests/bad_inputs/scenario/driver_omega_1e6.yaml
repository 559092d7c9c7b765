# Bad input: driver[0].omega_radps is 1e6 rad/s
name: bad_input
seed: 1
site: ../../../scenes/hall/site.yaml
duration_s: 0.5
start: {x_m: 1.7, y_m: 1.55, yaw_deg: -90.0}
driver:
  - {action: turn, omega_radps: 1.0e6, duration_s: 0.5}
