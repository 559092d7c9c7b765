# The shipped site: a hall of unfinished concrete walls modelled on the paper's
# experiment (Gawel et al., Sec. IV). See docs/scenes.md.
name: hall
mesh: hall.obj                  # as-planned building model (building frame, metres)
default_material: concrete
# As-planned materials of named components (the as-built world may change them,
# see a scenario's as_built.components[].material).
component_materials:
  window_west: glass
# Task points used by scenarios and tests: a point on a component's face and the
# wall the HAL lateral beam is expected to measure against.
reference_points:
  A: {component: wall_A, point_m: [1.7, 0.0, 1.0], normal: [0, 1, 0], lateral_reference: wall_west}
  B: {component: wall_B, point_m: [12.5, 16.0, 1.0], normal: [0, -1, 0], lateral_reference: wall_east}
  C: {component: wall_C, point_m: [20.0, 7.9, 1.0], normal: [0, -1, 0], lateral_reference: wall_east}
