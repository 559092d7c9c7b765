# Bad input: a binary STL whose header counts 1000 triangles and holds 2
name: stl_truncated
mesh: model.stl
