# Bad input: driver[0].q_deg holds NaN
name: bad_input
seed: 1
site: ../../../scenes/hall/site.yaml
duration_s: 0.5
start: {x_m: 1.7, y_m: 1.55, yaw_deg: -90.0}
driver:
  - {action: arm, q_deg: [0, .nan, 90, 180, 180, 180], duration_s: 0.5}
