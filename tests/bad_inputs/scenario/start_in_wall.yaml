# Bad input: a start pose 5 cm from wall_A's centre line, the base inside the wall
name: start_in_wall
seed: 1
site: ../../../scenes/hall/site.yaml
duration_s: 2
start: {x_m: 3.0, y_m: 0.05, yaw_deg: 0}
