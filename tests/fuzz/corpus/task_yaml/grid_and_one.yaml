tasks:
  - id: B_grid
    type: mark
    component: wall_B
    position_m: [12.5, 16.0, 1.0]
    lateral_reference: wall_east
    pattern: {rows: 3, cols: 3, spacing_m: 0.05}
  - {id: A_one, component: wall_A, position_m: [1.7, 0.0, 1.0], hal: false}
