# Unit tests of valvesim_mesh. gmsh and VTK are linked here too: the reader tests
# build their input files through the gmsh API and VTK's XML writer.
add_executable(test_mesh
  test_checks.cpp
  test_generators.cpp
  test_readers.cpp
  test_selection.cpp
  test_surface.cpp
  test_write_mesh.cpp)
valvesim_target_defaults(test_mesh)
target_link_libraries(test_mesh PRIVATE valvesim_mesh valvesim::gmsh ${VALVESIM_VTK_IO}
                      GTest::gtest_main)
vtk_module_autoinit(TARGETS test_mesh MODULES ${VALVESIM_VTK_IO})
gtest_discover_tests(test_mesh TEST_PREFIX "mesh." DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS unit)
