# Performance benchmarks (not tests): see bench/README.md.
add_executable(valvesim_bench_solid solid_newton_bench.cpp)
valvesim_target_defaults(valvesim_bench_solid)
target_link_libraries(valvesim_bench_solid PRIVATE valvesim_solid valvesim_mesh)

add_executable(valvesim_bench_fluid fluid_step_bench.cpp)
valvesim_target_defaults(valvesim_bench_fluid)
target_link_libraries(valvesim_bench_fluid PRIVATE valvesim_fluid nlohmann_json::nlohmann_json
                      PkgConfig::PETSC HDF5::HDF5 MPI::MPI_CXX)

add_executable(valvesim_bench_ib ib_level_set_bench.cpp)
valvesim_target_defaults(valvesim_bench_ib)
target_link_libraries(valvesim_bench_ib PRIVATE valvesim_ib valvesim_mesh valvesim_fluid
                      PkgConfig::PETSC MPI::MPI_CXX)

add_executable(valvesim_bench_fsi fsi_step_bench.cpp)
valvesim_target_defaults(valvesim_bench_fsi)
target_link_libraries(valvesim_bench_fsi PRIVATE valvesim_fsi valvesim_mesh PkgConfig::PETSC
                      MPI::MPI_CXX)

add_executable(valvesim_bench_preprocess preprocess_bench.cpp)
valvesim_target_defaults(valvesim_bench_preprocess)
target_link_libraries(valvesim_bench_preprocess PRIVATE valvesim_preprocess valvesim_io
                      CLI11::CLI11 nlohmann_json::nlohmann_json)
