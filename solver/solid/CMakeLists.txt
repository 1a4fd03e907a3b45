# solver/solid: solid-shell and hex elements, materials, assembly, Newton,
# Newmark/generalised-alpha. Physics only: no file I/O.
add_library(valvesim_solid
  materials.cpp
  hex_element.cpp
  solid_system.cpp
  solid_solver.cpp)
valvesim_target_defaults(valvesim_solid)
target_link_libraries(valvesim_solid PUBLIC valvesim_core Eigen3::Eigen PRIVATE valvesim::suitesparse)

# The case layer: case-file schema, model building, outputs (uses config, mesh, io).
add_library(valvesim_solid_case case/solid_case_schema.cpp case/solid_case.cpp)
valvesim_target_defaults(valvesim_solid_case)
target_link_libraries(valvesim_solid_case PUBLIC valvesim_solid valvesim_config
                      PRIVATE valvesim_mesh valvesim_io)

# `valvesim verify solid`.
add_library(valvesim_solid_verify verify/solid_verification.cpp)
valvesim_target_defaults(valvesim_solid_verify)
target_link_libraries(valvesim_solid_verify PUBLIC valvesim_core PRIVATE valvesim_solid_case valvesim_config)
