# Unit tests of valvesim_ib: level sets of closed bodies, lumens and thin leaflets.
add_executable(test_ib level_set_test.cpp)
target_sources(test_ib PRIVATE traction_test.cpp immersed_flow_test.cpp cut_cell_test.cpp
                               reconstruction_test.cpp gap_closing_test.cpp)
valvesim_target_defaults(test_ib)
target_link_libraries(test_ib PRIVATE valvesim_ib valvesim_mesh GTest::gtest_main)
target_link_libraries(test_ib PRIVATE valvesim_fluid)
gtest_discover_tests(test_ib TEST_PREFIX "ib." DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS unit)

# Immersed bodies on 2 ranks against 1 (label mpi): its own main (MPI and PETSc set up once,
# every rank runs every case). Open MPI refuses root without the two ALLOW variables.
add_executable(test_ib_mpi immersed_mpi_test.cpp)
valvesim_target_defaults(test_ib_mpi)
target_link_libraries(test_ib_mpi PRIVATE valvesim_ib valvesim_mesh valvesim_fluid GTest::gtest
                      MPI::MPI_CXX)
find_program(VALVESIM_MPIEXEC NAMES mpiexec mpirun REQUIRED)
add_test(NAME ib.mpi-ranks
         COMMAND ${VALVESIM_MPIEXEC} --oversubscribe -np 2 $<TARGET_FILE:test_ib_mpi>)
set_tests_properties(ib.mpi-ranks PROPERTIES LABELS mpi TIMEOUT 600
  ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")

# The verification cases of `valvesim verify ib`, one CTest test each (label verification),
# at CI sizes; `valvesim verify ib --full` runs the full sizes.
foreach(case couette-rotating pipe-poiseuille-immersed hydrostatic closed-leaflet-leak)
  add_test(NAME verify.ib.${case} COMMAND valvesim --log-level warn verify ib --case ${case})
  set_tests_properties(verify.ib.${case} PROPERTIES LABELS verification TIMEOUT 1500)
endforeach()

# The fluid wedge between two immersed bodies (tests/ib/data/wedge-corner/wedge-corner.yaml):
# it blew up at t = 2 s before reconstructed points were kept off the projection's way; the
# run fails (non-zero exit) when the flow becomes non-finite or the Poisson solve diverges.
add_test(NAME ib.wedge-corner
         COMMAND valvesim --log-level warn case
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/wedge-corner/wedge-corner.yaml
                 --output ${CMAKE_CURRENT_BINARY_DIR}/wedge-corner)
set_tests_properties(ib.wedge-corner PROPERTIES LABELS unit TIMEOUT 600)
