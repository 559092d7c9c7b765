# Bad input: as_built.objects[0] placed 1e12 m away
name: bad_input
seed: 1
site: ../../../scenes/hall/site.yaml
duration_s: 0.5
start: {x_m: 1.7, y_m: 1.55, yaw_deg: -90.0}
driver:
  - {action: stop, duration_s: 0.5}
as_built:
  objects:
    - {name: box, shape: box, size_m: [0.6, 0.4, 0.5], position_m: [1.0e12, 2.5, 0.25], material: cardboard}
