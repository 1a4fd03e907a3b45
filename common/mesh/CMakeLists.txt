# valvesim_mesh: hexahedral volume meshes for the solid solver (generators,
# readers, set selection, checks) and triangulated surfaces of immersed bodies.
# gmsh and VTK are private: only gmsh_session.cpp, read_gmsh.cpp, read_vtu.cpp,
# read_surface.cpp and write_mesh.cpp include them. valvesim_io (private) lends the surface writer its
# atomic output and VTK error capture.
add_library(valvesim_mesh
  checks.cpp
  generators.cpp
  gmsh_session.cpp
  hex_geometry.cpp
  read_gmsh.cpp
  read_mesh.cpp
  read_surface.cpp
  read_vtu.cpp
  selection.cpp
  surface_mesh.cpp
  write_mesh.cpp)
valvesim_target_defaults(valvesim_mesh)
target_link_libraries(valvesim_mesh
  PUBLIC valvesim_core Eigen3::Eigen
  PRIVATE valvesim_io valvesim::gmsh ${VALVESIM_VTK_IO})
vtk_module_autoinit(TARGETS valvesim_mesh MODULES ${VALVESIM_VTK_IO})
