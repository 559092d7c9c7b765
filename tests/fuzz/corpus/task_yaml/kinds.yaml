tasks:
  - {id: a, type: reach, tool: marker}
  - {id: b}
  - {id: A_row, type: mark, location: A, group: e2e, pattern: {rows: 1, cols: 3, spacing_m: 0.05}}
