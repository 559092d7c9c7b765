# Bad input: an OBJ cut off mid-file: a face names vertices never written
name: mesh_truncated
mesh: model.obj
