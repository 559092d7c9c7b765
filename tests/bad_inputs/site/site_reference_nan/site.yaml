# Bad input: reference_points.A.point_m holds NaN
name: site_reference_nan
mesh: ../mesh_ok/model.obj
reference_points:
  A: {component: floor, point_m: [.nan, 0, 1], normal: [0, 1, 0]}
