# Bad input: a glTF whose JSON is cut off
name: gltf_malformed
mesh: model.gltf
