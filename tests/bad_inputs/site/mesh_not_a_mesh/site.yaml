# Bad input: a text file (a README) named .obj
name: mesh_not_a_mesh
mesh: model.obj
