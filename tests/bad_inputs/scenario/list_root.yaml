# Bad input: the file is a list, not a mapping
- name: bad_input
- site: ../../../scenes/hall/site.yaml
