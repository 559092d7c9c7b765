# Bad input: reference_points.A.point_m 1 km from the building
name: site_reference_far
mesh: ../mesh_ok/model.obj
reference_points:
  A: {component: floor, point_m: [1000, 1, 0], normal: [0, 0, 1]}
