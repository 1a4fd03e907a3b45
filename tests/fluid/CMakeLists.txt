add_subdirectory(boundary)

add_executable(test_fluid_solver fluid_solver_test.cpp axis_test.cpp fields_file_test.cpp)
valvesim_target_defaults(test_fluid_solver)
target_link_libraries(test_fluid_solver PRIVATE valvesim_fluid GTest::gtest_main HDF5::HDF5 MPI::MPI_CXX)
gtest_discover_tests(test_fluid_solver DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS unit)

# The verification cases of `valvesim verify fluid`, one CTest test each (label
# verification), at CI sizes; `valvesim verify fluid --full` runs the full sizes.
foreach(case taylor-green-order ethier-steinman poiseuille-stretched ghia-re100 ghia-re1000
        divergence restart)
  add_test(NAME verify.fluid.${case}
           COMMAND valvesim --log-level warn verify fluid --case ${case})
  set_tests_properties(verify.fluid.${case} PROPERTIES LABELS verification TIMEOUT 1500)
endforeach()

# 1 vs 2 ranks (label mpi). Open MPI refuses root without these two variables.
find_program(VALVESIM_MPIEXEC NAMES mpiexec mpirun REQUIRED)
add_test(NAME verify.fluid.mpi-ranks
         COMMAND ${VALVESIM_MPIEXEC} --oversubscribe -np 2 $<TARGET_FILE:valvesim> --log-level warn
                 verify fluid --case mpi-ranks)
set_tests_properties(verify.fluid.mpi-ranks PROPERTIES LABELS "mpi;verification" TIMEOUT 600
  ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")

# `mpirun -np 2 valvesim case ...` runs a flow case end to end (fields, XDMF, checkpoint).
add_test(NAME fluid.case.mpirun
         COMMAND ${VALVESIM_MPIEXEC} --oversubscribe -np 2 $<TARGET_FILE:valvesim> --log-level warn
                 case ${PROJECT_SOURCE_DIR}/data/verify/fluid/taylor-green.yaml --set n=16
                 --set end_time=0.5 --set interval=0.25
                 --output ${CMAKE_CURRENT_BINARY_DIR}/mpirun-case)
set_tests_properties(fluid.case.mpirun PROPERTIES LABELS "mpi;unit" TIMEOUT 300
  ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
