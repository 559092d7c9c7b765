# Bad input: tasks[0] a dot in the middle of the room, on no component face
name: bad_input
seed: 1
site: ../../../scenes/hall/site.yaml
duration_s: 0.5
start: {x_m: 1.7, y_m: 1.55, yaw_deg: -90.0}
tasks:
  - {id: t, type: mark, component: wall_A, position_m: [5.0, 5.0, 1.0]}
