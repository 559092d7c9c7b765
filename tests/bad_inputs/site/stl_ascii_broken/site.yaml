# Bad input: an ASCII STL with a facet never ended
name: stl_ascii_broken
mesh: model.stl
