# Navigation acceptance (issue #5, scenario 2): a worker steps into the planned
# path mid-way. The base plans across the hall's south half; the worker walks
# from the south wall onto the straight line between start and goal and stays
# there. The map update marks the worker, the navigator finds the collision on
# the remaining path and re-plans around; the goal is reached without contact.
name: navigation_dynamic_obstacle
description: A worker steps into the planned path mid-way; re-plan and reach the goal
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
goals:
  - {x_m: 16.0, y_m: 1.6, yaw_rad: 0.0}
record:
  lidar_every_n_scans: 0
  imu: false
render: {enabled: false}
