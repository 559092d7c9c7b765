# Bad input: duration_s is 1e9 s (31 years)
name: bad_input
site: ../../../scenes/hall/site.yaml
duration_s: 1e9
start: {x_m: 1.7, y_m: 1.55, yaw_deg: -90.0}
driver:
  - {action: stop, duration_s: 0.5}
