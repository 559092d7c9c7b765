# Navigation acceptance (issue #5, scenario 3): the same as
# navigation_dynamic_obstacle.yaml with the building model withheld from the
# navigator: its map starts empty and is built from the LiDAR while driving
# (optimistic: unknown is free). HAL and the estimator still use the model.
#
# Scenario 2: a worker steps into the planned
# path mid-way. The base plans across the hall's south half; the worker walks
# from the south wall onto the straight line between start and goal and stays
# there. The map update marks the worker, the navigator finds the collision on
# the remaining path and re-plans around; the goal is reached without contact.
name: navigation_no_model
description: The dynamic-obstacle drive with no building model for the map (mapping from scratch)
seed: 9
site: ../scenes/hall/site.yaml
duration_s: 120.0
start: {x_m: 3.0, y_m: 1.6, yaw_deg: 0.0}
as_built:
  dynamic_obstacles:
    - name: worker
      size_m: [0.5, 0.4, 1.8]
      path:
        - {t_s: 0.0, x_m: 10.5, y_m: -0.3}
        - {t_s: 4.0, x_m: 10.5, y_m: -0.3}
        - {t_s: 8.0, x_m: 10.5, y_m: 1.6}
        - {t_s: 120.0, x_m: 10.5, y_m: 1.6}
stack:
  estimator: {}
  manager: {seed_map_from_model: false}
goals:
  - {x_m: 16.0, y_m: 1.6, yaw_rad: 0.0}
record:
  lidar_every_n_scans: 0
  imu: false
render: {enabled: false}
