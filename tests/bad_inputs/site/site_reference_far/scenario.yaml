# Bad input: a task at reference point A, which lies 1 km from the building (site.yaml beside this file).
name: reference_far
site: site.yaml
duration_s: 0.5
start: {x_m: 5.0, y_m: 5.0}
tasks:
  - {id: dot, type: mark, location: A}
