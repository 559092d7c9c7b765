# Bad input (support file): a head calibration with a broken flow list
sensors:
  - rotation_rad: [0.001, 0.002, 0
