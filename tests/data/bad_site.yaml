# A site naming a component the IFC house does not have (tests/CMakeLists.txt).
name: bad_site
mesh: ../../scenes/house/house.ifc
component_materials:
  "Fenster X": glass
