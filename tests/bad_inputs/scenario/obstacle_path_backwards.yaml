# Bad input: dynamic obstacle path times go backwards
name: bad_input
seed: 1
site: ../../../scenes/hall/site.yaml
duration_s: 0.5
start: {x_m: 1.7, y_m: 1.55, yaw_deg: -90.0}
driver:
  - {action: stop, duration_s: 0.5}
as_built:
  dynamic_obstacles:
    - name: worker
      size_m: [0.5, 0.4, 1.8]
      path:
        - {t_s: 5.0, x_m: 6.0, y_m: 1.5}
        - {t_s: 1.0, x_m: 6.0, y_m: 6.0}
