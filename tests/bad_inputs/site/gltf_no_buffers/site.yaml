# Bad input: a glTF naming an accessor and buffer that do not exist
name: gltf_no_buffers
mesh: model.gltf
