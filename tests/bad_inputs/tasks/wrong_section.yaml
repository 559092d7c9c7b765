# Bad input (support file): a task file with goals: where tasks: belong.
goals:
  - {x_m: 3.0, y_m: 3.0}
