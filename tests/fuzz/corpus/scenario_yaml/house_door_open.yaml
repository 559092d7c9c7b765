# Issue #22's acceptance, in a real building model: the two-storey house
# exported as IFC 2x3 (scenes/house). The robot works on the ground floor (the
# storey whose floor is under the start; the upper slab, the upper storey and
# the roof are cut from the stack's model, so the map's floor is the ground
# floor's). It drives from the living room through the open 1.6 m double door in the
# kitchen partition and ends facing west (heading 180 deg).
name: house_door_open
description: Living room to kitchen through the open door of an IFC house, ending at heading 180 deg
seed: 22
site: ../scenes/house/site.yaml
duration_s: 90.0
start: {x_m: 2.5, y_m: 4.0, yaw_deg: 0.0}
stack:
  estimator: {}
goals:
  - {x_m: 9.5, y_m: 4.0, yaw_rad: 3.141592653589793}   # exactly 180 deg
record:
  lidar_every_n_scans: 0
  imu: false
render: {enabled: false}
