# Bad input: driver[0].v_mps 5 m/s, beyond the base's limit
name: bad_input
seed: 1
site: ../../../scenes/hall/site.yaml
duration_s: 0.5
start: {x_m: 1.7, y_m: 1.55, yaw_deg: -90.0}
driver:
  - {action: drive, v_mps: -5.0, duration_s: 0.5}
