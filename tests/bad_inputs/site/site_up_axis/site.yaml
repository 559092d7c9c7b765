# Bad input: mesh_up_axis is not auto, y or z
name: site_up_axis
mesh: ../mesh_ok/model.obj
mesh_up_axis: x
