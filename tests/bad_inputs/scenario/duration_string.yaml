# Bad input: duration_s is a string
name: bad_input
site: ../../../scenes/hall/site.yaml
duration_s: ten seconds
start: {x_m: 1.7, y_m: 1.55, yaw_deg: -90.0}
driver:
  - {action: stop, duration_s: 0.5}
