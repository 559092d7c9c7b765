# Bad input: driver[0].q_deg with 5 of 6 joints
name: bad_input
seed: 1
site: ../../../scenes/hall/site.yaml
duration_s: 0.5
start: {x_m: 1.7, y_m: 1.55, yaw_deg: -90.0}
driver:
  - {action: arm, q_deg: [0, 180, 90, 180, 180, 180], duration_s: 0.5}
  - {action: arm, q_deg: [0, 180, 90, 180, 180], duration_s: 0.5}
