# Bad input: a misspelt site key (meshes:)
name: site_unknown_key
mesh: ../mesh_ok/model.obj
meshes: model.obj
