# valvesim_mesh: hexahedral volume meshes for the solid solver (generators,
# readers, set selection, checks). gmsh and VTK are private: only read_gmsh.cpp
# and read_vtu.cpp include them.
add_library(valvesim_mesh
  checks.cpp
  generators.cpp
  hex_geometry.cpp
  read_gmsh.cpp
  read_mesh.cpp
  read_vtu.cpp
  selection.cpp)
valvesim_target_defaults(valvesim_mesh)
target_link_libraries(valvesim_mesh
  PUBLIC valvesim_core Eigen3::Eigen
  PRIVATE valvesim::gmsh ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS valvesim_mesh MODULES ${VTK_LIBRARIES})
