# Bad input: the site is a directory
name: bad_input
site: ../site
duration_s: 0.5
start: {x_m: 1.7, y_m: 1.55, yaw_deg: -90.0}
driver:
  - {action: stop, duration_s: 0.5}
