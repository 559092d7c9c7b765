# Bad input: reference_points.A.normal is the zero vector
name: site_reference_normal_zero
mesh: ../mesh_ok/model.obj
reference_points:
  A: {component: floor, point_m: [1, 1, 0], normal: [0, 0, 0]}
