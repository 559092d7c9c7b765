# Bad input: goals[0].yaw_deg 1e308
name: bad_input
seed: 1
site: ../../../scenes/hall/site.yaml
duration_s: 0.5
start: {x_m: 1.7, y_m: 1.55, yaw_deg: -90.0}
goals:
  - {x_m: 3.0, y_m: 3.0, yaw_deg: 1e308}
