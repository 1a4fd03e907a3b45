# Performance benchmarks (not tests): see bench/README.md.
add_executable(valvesim_bench_solid solid_newton_bench.cpp)
valvesim_target_defaults(valvesim_bench_solid)
target_link_libraries(valvesim_bench_solid PRIVATE valvesim_solid valvesim_mesh)
