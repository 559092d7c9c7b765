# Bad input: operator[0].command unknown
name: bad_input
seed: 1
site: ../../../scenes/hall/site.yaml
duration_s: 0.5
start: {x_m: 1.7, y_m: 1.55, yaw_deg: -90.0}
tasks:
  - {id: t, type: mark, location: A}
operator:
  - {t_s: 1.0, command: explode}
