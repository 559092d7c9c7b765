# Bad input: start is a list
name: bad_input
seed: 1
site: ../../../scenes/hall/site.yaml
duration_s: 0.5
start: [1.7, 1.55, -90]
driver:
  - {action: stop, duration_s: 0.5}
