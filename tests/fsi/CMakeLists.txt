# Unit tests of solver/fsi: the coupling accelerators on model problems, the interface
# transfer (force and moment conservation).
add_executable(test_fsi accelerator_test.cpp interface_test.cpp)
valvesim_target_defaults(test_fsi)
target_link_libraries(test_fsi PRIVATE valvesim_fsi_accel valvesim_fsi_interface GTest::gtest_main)
gtest_discover_tests(test_fsi TEST_PREFIX "fsi." DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS unit)

# The coupled step on a case with a known end state (label verification: ~1 min).
add_executable(test_fsi_coupled coupled_test.cpp)
valvesim_target_defaults(test_fsi_coupled)
target_link_libraries(test_fsi_coupled PRIVATE valvesim_fsi valvesim_mesh GTest::gtest_main)
gtest_discover_tests(test_fsi_coupled TEST_PREFIX "fsi." PROPERTIES LABELS verification
                     DISCOVERY_TIMEOUT 60)

# The coupled step on 2 ranks against 1 (label mpi): its own main (MPI and PETSc set up once).
add_executable(test_fsi_mpi coupled_mpi_test.cpp)
valvesim_target_defaults(test_fsi_mpi)
target_link_libraries(test_fsi_mpi PRIVATE valvesim_fsi valvesim_mesh GTest::gtest MPI::MPI_CXX)
add_test(NAME fsi.mpi-ranks
         COMMAND ${VALVESIM_MPIEXEC} --oversubscribe -np 2 $<TARGET_FILE:test_fsi_mpi>)
set_tests_properties(fsi.mpi-ranks PROPERTIES LABELS mpi TIMEOUT 600
  ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")

# Fluid-structure case files (label verification: the bundled example on a coarse grid,
# restart exactness, bad input; ~1 min).
add_executable(test_fsi_case fsi_case_test.cpp)
valvesim_target_defaults(test_fsi_case)
target_compile_definitions(test_fsi_case PRIVATE VALVESIM_EXAMPLES="${PROJECT_SOURCE_DIR}/data/examples")
target_link_libraries(test_fsi_case PRIVATE valvesim_fsi_case valvesim_fluid_case valvesim_solid_case
                      valvesim_config GTest::gtest_main)
gtest_discover_tests(test_fsi_case TEST_PREFIX "fsi." PROPERTIES LABELS verification
                     DISCOVERY_TIMEOUT 60)

# A coupled case file on 2 ranks: a run restarted from its checkpoint equals the uninterrupted
# one bitwise (label mpi).
add_test(NAME fsi.case-restart-2-ranks
         COMMAND ${CMAKE_COMMAND} -DMPIEXEC=${VALVESIM_MPIEXEC} -DVALVESIM=$<TARGET_FILE:valvesim>
                 -DCASE=${PROJECT_SOURCE_DIR}/data/examples/flexible-plate-duct.yaml
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/restart-2-ranks
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/restart_ranks.cmake)
set_tests_properties(fsi.case-restart-2-ranks PROPERTIES LABELS mpi TIMEOUT 600
  ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")

# The cases of `valvesim verify fsi`, one CTest test each (label verification), at CI sizes;
# `valvesim verify fsi --full` runs the full sizes (flexible-bottom-cavity: CI size to t = 8 s;
# its --full run to 70 s still fails near t = 9.5-9.9 s, docs/verification.md).
foreach(case plate-duct-static accelerator-comparison flexible-bottom-cavity)
  add_test(NAME verify.fsi.${case} COMMAND valvesim --log-level warn verify fsi --case ${case})
  set_tests_properties(verify.fsi.${case} PROPERTIES LABELS verification TIMEOUT 1500)
endforeach()
