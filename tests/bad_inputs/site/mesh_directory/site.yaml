# Bad input: the mesh is a directory
name: mesh_directory
mesh: ../mesh_directory
