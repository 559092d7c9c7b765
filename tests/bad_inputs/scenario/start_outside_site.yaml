# Bad input: start 1000 km away from the site
name: bad_input
seed: 1
site: ../../../scenes/hall/site.yaml
duration_s: 0.5
start: {x_m: 1.0e6, y_m: 1.55, yaw_deg: -90.0}
driver:
  - {action: stop, duration_s: 0.5}
