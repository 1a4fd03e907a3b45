# solver/solid: solid-shell and hex elements, materials, assembly, Newton,
# Newmark/generalised-alpha. Physics only: no file I/O.
add_library(valvesim_solid
  materials.cpp
  hex_element.cpp
  solid_system.cpp
  solid_solver.cpp)
valvesim_target_defaults(valvesim_solid)
target_link_libraries(valvesim_solid PUBLIC valvesim_core Eigen3::Eigen PRIVATE valvesim::suitesparse)
