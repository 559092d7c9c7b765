# Bad input: billion laughs inside a known field (driver): the aliases expand to 9^6 steps
name: bad_input
seed: 1
site: ../../../scenes/hall/site.yaml
duration_s: 0.5
start: {x_m: 1.7, y_m: 1.55, yaw_deg: -90.0}
x-a: &a [{action: stop, duration_s: 0.1}, {action: stop, duration_s: 0.1}, {action: stop, duration_s: 0.1}]
x-b: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a]
x-c: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b]
driver: [*c, *c, *c, *c, *c, *c, *c, *c, *c]
