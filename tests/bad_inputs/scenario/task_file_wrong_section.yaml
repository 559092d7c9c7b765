# Bad input: task_file holds goals:, not tasks:
name: bad_input
seed: 1
site: ../../../scenes/hall/site.yaml
duration_s: 0.5
start: {x_m: 1.7, y_m: 1.55, yaw_deg: -90.0}
task_file: ../tasks/wrong_section.yaml
