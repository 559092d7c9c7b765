# Bad input: reference_points.A names no component
name: site_reference_unknown_component
mesh: ../mesh_ok/model.obj
reference_points:
  A: {component: wall_Q, point_m: [1, 0, 1], normal: [0, 1, 0]}
