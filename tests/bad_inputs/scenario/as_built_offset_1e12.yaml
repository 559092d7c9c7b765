# Bad input: as_built offset of 1e12 m
name: bad_input
seed: 1
site: ../../../scenes/hall/site.yaml
duration_s: 0.5
start: {x_m: 1.7, y_m: 1.55, yaw_deg: -90.0}
driver:
  - {action: stop, duration_s: 0.5}
as_built:
  components:
    - {component: wall_east, offset_m: [1.0e12, 0.0, 0.0]}
