# Bad input: an empty OBJ file (0 bytes)
name: mesh_empty
mesh: model.obj
