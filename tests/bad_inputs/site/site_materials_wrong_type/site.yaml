# Bad input: materials is a list
name: site_materials_wrong_type
mesh: ../mesh_ok/model.obj
materials: [concrete, brick]
