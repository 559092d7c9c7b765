# Bad input: an OBJ with comments and no geometry
name: mesh_comments_only
mesh: model.obj
