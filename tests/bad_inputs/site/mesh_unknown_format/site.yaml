# Bad input: a mesh in a format no loader knows (.xyz)
name: mesh_unknown_format
mesh: model.xyz
