# Bad input (support file): a task file whose second line breaks YAML.
tasks:
  - {id: t, type: mark, location: A
