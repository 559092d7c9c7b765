# Bad input: a mission whose start pose puts the robot into a column of the hall
name: start_in_column
seed: 1
site: ../../../scenes/hall/site.yaml
duration_s: 2
start: {x_m: 4.6, y_m: 7.4, yaw_deg: 90}
goals:
  - {x_m: 3.0, y_m: 3.0, yaw_rad: 0.0}
