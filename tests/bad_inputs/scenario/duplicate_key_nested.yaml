# Bad input: start.x_m given twice
name: bad_input
seed: 1
site: ../../../scenes/hall/site.yaml
duration_s: 0.5
start:
  x_m: 1.7
  y_m: 1.55
  x_m: 30.0
driver:
  - {action: stop, duration_s: 0.5}
