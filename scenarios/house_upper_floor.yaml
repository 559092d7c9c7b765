# Issue #22: work on the upper storey of the IFC house (scenes/house). The
# scenario names the storey; the robot starts on its slab at 3 m, the stack's
# model is what reaches into that storey's band (its slab, its walls, the
# railing; not the ground floor's slab, furniture or ceiling), the estimator
# starts at the storey's height, and the base drives across the upper floor.
name: house_upper_floor
description: A drive on the upper storey of the IFC house, the storey named in the scenario
seed: 22
site: ../scenes/house/site.yaml
storey: Obergeschoss
duration_s: 40.0
start: {x_m: 8.0, y_m: 3.0, yaw_deg: 0.0}
stack:
  estimator: {}
goals:
  - {x_m: 10.0, y_m: 5.0, yaw_rad: 1.57}
record:
  lidar_every_n_scans: 0
  imu: false
render: {enabled: false}
