# Bad input: the mesh is /dev/zero (a device that never ends)
name: mesh_dev_zero
mesh: /dev/zero
