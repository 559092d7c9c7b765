# Bad input: component_materials.floor names no material
name: site_material_unknown
mesh: ../mesh_ok/model.obj
component_materials:
  floor: cheese
