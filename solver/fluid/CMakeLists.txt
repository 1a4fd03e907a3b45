# solver/fluid: incompressible Navier-Stokes on a staggered Cartesian grid (PETSc DMDA,
# KSP with hypre). PETSc stays PRIVATE: no public header includes it.
add_subdirectory(boundary)

add_library(valvesim_fluid fluid_solver.cpp)
valvesim_target_defaults(valvesim_fluid)
target_link_libraries(valvesim_fluid PUBLIC valvesim_grid Eigen3::Eigen
                      PRIVATE PkgConfig::PETSC HDF5::HDF5 MPI::MPI_CXX)

# The case layer: case-file schema, model building, the time loop and its outputs; it also
# places immersed bodies (solver/ib) in the flow, the one place that knows both.
add_library(valvesim_fluid_case case/fluid_case_schema.cpp case/fluid_case.cpp
            case/immersed_bodies.cpp)
valvesim_target_defaults(valvesim_fluid_case)
target_link_libraries(valvesim_fluid_case PUBLIC valvesim_fluid valvesim_config
                      PRIVATE valvesim_fluid_boundary valvesim_io valvesim_ib valvesim_mesh)

# `valvesim verify fluid`.
add_library(valvesim_fluid_verify verify/fluid_verification.cpp verify/ib_verification.cpp)
valvesim_target_defaults(valvesim_fluid_verify)
target_link_libraries(valvesim_fluid_verify PUBLIC valvesim_core PRIVATE valvesim_fluid_case valvesim_config valvesim_mesh)
