# Bad input: an OBJ vertex with NaN coordinates
name: mesh_nan
mesh: model.obj
