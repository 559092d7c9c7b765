# Bad input: billion laughs: nine levels of aliases, each nine copies of the one before
name: bad_input
seed: 1
site: ../../../scenes/hall/site.yaml
duration_s: 0.5
start: {x_m: 1.7, y_m: 1.55, yaw_deg: -90.0}
driver:
  - {action: stop, duration_s: 0.5}
a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]
b: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a]
c: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b]
d: &d [*c, *c, *c, *c, *c, *c, *c, *c, *c]
e: &e [*d, *d, *d, *d, *d, *d, *d, *d, *d]
f: &f [*e, *e, *e, *e, *e, *e, *e, *e, *e]
g: &g [*f, *f, *f, *f, *f, *f, *f, *f, *f]
h: &h [*g, *g, *g, *g, *g, *g, *g, *g, *g]
i: &i [*h, *h, *h, *h, *h, *h, *h, *h, *h]
