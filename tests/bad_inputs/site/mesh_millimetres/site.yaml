# Bad input: the room modelled in millimetres (10000 units across)
name: mesh_millimetres
mesh: model.obj
