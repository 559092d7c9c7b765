# Bad input: as_built.objects[0] a box of 1e9 m
name: bad_input
seed: 1
site: ../../../scenes/hall/site.yaml
duration_s: 0.5
start: {x_m: 1.7, y_m: 1.55, yaw_deg: -90.0}
driver:
  - {action: stop, duration_s: 0.5}
as_built:
  objects:
    - {name: box, shape: box, size_m: [1.0e9, 0.4, 0.5], position_m: [4.0, 2.5, 0.25], material: cardboard}
