# Bad input: an OBJ vertex at infinity
name: mesh_inf
mesh: model.obj
