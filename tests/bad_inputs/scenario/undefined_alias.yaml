# Bad input: an alias to an anchor that does not exist
name: bad_input
seed: 1
site: ../../../scenes/hall/site.yaml
duration_s: 0.5
start: *nowhere
driver:
  - {action: stop, duration_s: 0.5}
