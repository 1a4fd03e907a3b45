# Unit tests of valvesim_io. VTK is linked only so the .pvd test can check the file
# with VTK's own XML parser (an independent reader, not our hand-written one).
add_executable(test_io
  atomic_file_test.cpp
  checksum_test.cpp
  csv_writer_test.cpp
  hdf5_file_test.cpp
  pvd_writer_test.cpp
  vtu_writer_test.cpp
  xdmf_writer_test.cpp)
valvesim_target_defaults(test_io)
target_link_libraries(test_io PRIVATE valvesim_io GTest::gtest_main ${VALVESIM_VTK_IO})
vtk_module_autoinit(TARGETS test_io MODULES ${VALVESIM_VTK_IO})
gtest_discover_tests(test_io DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS unit)
