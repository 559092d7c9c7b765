# Bad input: a PLY header promising 8 vertices and 12 faces, with 3 vertices
name: ply_truncated
mesh: model.ply
