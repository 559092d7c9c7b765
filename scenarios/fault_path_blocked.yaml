# Fault scenario (issue #23): a path blocked for good. house_door_open's drive
# from the living room into the kitchen of the IFC house, whose only way in is
# the 1.6 m double door in the kitchen partition (house_door_closed: with the
# door shut there is no path). Between 2 and 4 s a pallet is pushed across
# the far side of the door (0.5 m behind the partition, 1.8 m wide) and left
# there, before the robot can be near the door at any seed (moved in at 8-10 s
# or 12-14 s it ran into the robot at one seed of five: when the drive starts
# varies with the planner's seed). The LiDAR sees it through the opening, the re-plan
# finds no path, the manager holds the base still and retries planning every
# second for stack.manager.no_path_timeout_s (10 s), then fails the goal with
# the planner's reason (status tasks_failed, exit code 3). No contact; the
# base stopped within braking time of the first "no path" (results.json
# `faults`, docs/faults.md).
name: fault_path_blocked
description: A pallet closes the only way into the kitchen while the robot drives to it; the goal fails after bounded replans
seed: 22
site: ../scenes/house/site.yaml
duration_s: 45.0
start: {x_m: 2.5, y_m: 4.0, yaw_deg: 0.0}
as_built:
  dynamic_obstacles:
    - name: pallet
      size_m: [0.5, 1.8, 1.2]
      path:
        - {t_s: 0.0, x_m: 8.5, y_m: 1.5}
        - {t_s: 2.0, x_m: 8.5, y_m: 1.5}
        - {t_s: 4.0, x_m: 6.6, y_m: 4.0}
        - {t_s: 45.0, x_m: 6.6, y_m: 4.0}
stack:
  estimator: {}
goals:
  - {x_m: 9.5, y_m: 4.0, yaw_rad: 3.141592653589793}
record:
  lidar_every_n_scans: 0
  imu: false
render: {enabled: false}
