# Bad input: no mesh key
name: site_no_mesh
mesh: ''
