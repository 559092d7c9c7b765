# State estimation acceptance drive (issue #3): three minutes through the hall
# with turns, arcs, reversing and stops, a 60 s standstill, and a 5 s LiDAR
# dropout while driving. The scripted driver moves the robot open-loop; the
# stack's estimator (IMU + wheel odometry + ICP against the as-planned model)
# runs alongside and is compared with ground truth.
name: estimation_drive
description: 3-minute drive with turns and stops, a 60 s standstill and a 5 s LiDAR dropout
seed: 7
site: ../scenes/hall/site.yaml
duration_s: 180.0
start: {x_m: 14.5, y_m: 3.0, yaw_deg: 0.0}
as_built:
  components:
    - {component: wall_east, offset_m: [0.01, 0.0, 0.0], material: brick}
    - {component: floor_C, rotation_deg: [0.3, 0.0, 0.0], pivot_m: [20.125, 7.9, 0.0], feather_m: 1.0, feather_edges: [x_min, y_min]}
  objects:
    - {name: crates_1, shape: box, size_m: [1.2, 0.8, 1.0], position_m: [22.8, 1.0, 0.5], material: wood}
    - {name: crates_2, shape: box, size_m: [0.6, 0.6, 1.6], position_m: [13.0, 1.0, 0.8], material: cardboard}
    - {name: pipe_south, shape: cylinder, radius_m: 0.08, length_m: 10.0, position_m: [17.0, 0.3, 2.5], rotation_deg: [0, 90, 0], material: metal}
  dynamic_obstacles:
    - name: worker
      size_m: [0.5, 0.4, 1.8]
      loop: true
      path:
        - {t_s: 0.0, x_m: 10.0, y_m: 14.0}
        - {t_s: 20.0, x_m: 20.0, y_m: 14.0}
        - {t_s: 40.0, x_m: 10.0, y_m: 14.0}
sim:
  sensors:
    lidar:
      dropouts_s: [[121.0, 126.0]]
driver:
  - {action: stop, duration_s: 3.0}
  - {action: drive, v_mps: 0.4, duration_s: 10.0}
  - {action: stop, duration_s: 2.0}
  - {action: turn, omega_radps: 0.6, duration_s: 8.0}
  - {action: drive, v_mps: 0.35, duration_s: 8.0}
  - {action: arc, v_mps: 0.3, omega_radps: 0.25, duration_s: 10.0}
  - {action: stop, duration_s: 3.0}
  - {action: drive, v_mps: -0.3, duration_s: 6.0}
  - {action: stop, duration_s: 64.0}                    # the standstill: t = 50..114 s
  - {action: turn, omega_radps: 0.6, duration_s: 5.5}
  - {action: drive, v_mps: 0.35, duration_s: 10.0}      # LiDAR dropout t = 121..126 s
  - {action: arc, v_mps: 0.3, omega_radps: 0.3, duration_s: 8.0}
  - {action: drive, v_mps: -0.3, duration_s: 6.0}
  - {action: stop, duration_s: 4.0}
  - {action: arc, v_mps: -0.25, omega_radps: 0.3, duration_s: 10.0}
  - {action: stop, duration_s: 20.0}
stack:
  estimator:
    initial_pose_error: {x_m: 0.15, y_m: -0.10, yaw_deg: 3.0}
metrics:
  estimator_settle_s: 3.0
  standstill_windows_s: [[52.0, 112.0]]
  dropout_windows_s: [[121.0, 126.0]]
  recovery_time_s: 5.0
record:
  lidar_every_n_scans: 50
render: {width: 960, height: 720}
