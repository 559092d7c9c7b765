# Bad input: start.yaw_deg is 1e308: finite, but no heading
name: bad_input
seed: 1
site: ../../../scenes/hall/site.yaml
duration_s: 0.5
start: {x_m: 1.7, y_m: 1.55, yaw_deg: 1e308}
driver:
  - {action: stop, duration_s: 0.5}
