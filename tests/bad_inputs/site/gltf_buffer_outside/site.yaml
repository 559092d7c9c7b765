# Bad input: the glTF's buffer URI points outside the model's folder (../outside.bin)
name: gltf_buffer_outside
mesh: model/model.gltf
