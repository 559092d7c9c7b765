# Bad input: an OBJ face with vertex index 0 and a negative out-of-range index
name: mesh_face_index
mesh: model.obj
