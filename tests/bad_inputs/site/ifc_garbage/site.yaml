# Bad input: an .ifc file holding no STEP data
name: ifc_garbage
mesh: model.ifc
