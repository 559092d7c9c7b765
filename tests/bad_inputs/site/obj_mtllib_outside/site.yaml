# Bad input: the OBJ's mtllib points outside the model's folder (../../../../../etc/passwd)
name: obj_mtllib_outside
mesh: model/model.obj
