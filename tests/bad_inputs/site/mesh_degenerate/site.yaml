# Bad input: every triangle has zero area (collinear or repeated vertices)
name: mesh_degenerate
mesh: model.obj
