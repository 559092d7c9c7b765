# Bad input: duration_s is 0
name: bad_input
site: ../../../scenes/hall/site.yaml
duration_s: 0
start: {x_m: 1.7, y_m: 1.55, yaw_deg: -90.0}
driver:
  - {action: stop, duration_s: 0.5}
