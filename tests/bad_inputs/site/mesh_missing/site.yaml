# Bad input: the mesh file does not exist
name: mesh_missing
mesh: no_such_model.obj
