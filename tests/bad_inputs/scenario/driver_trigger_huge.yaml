# Bad input: driver[0].trigger_hz 1e9 Hz
name: bad_input
seed: 1
site: ../../../scenes/hall/site.yaml
duration_s: 0.5
start: {x_m: 1.7, y_m: 1.55, yaw_deg: -90.0}
driver:
  - {action: lds, count: 3, trigger_hz: 1.0e9}
