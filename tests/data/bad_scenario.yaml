# A deliberately malformed scenario for the CLI test: driver[1].action is unknown.
name: bad
site: ../../scenes/hall/site.yaml
driver:
  - {action: stop, duration_s: 1}
  - {action: fly, duration_s: 1}
