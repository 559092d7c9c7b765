# Bad input: a PNG signature and bytes named .obj
name: mesh_png_as_obj
mesh: model.obj
