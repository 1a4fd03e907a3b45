# Unit tests of solver/fsi: the coupling accelerators on model problems, the interface
# transfer (force and moment conservation).
add_executable(test_fsi accelerator_test.cpp interface_test.cpp)
valvesim_target_defaults(test_fsi)
target_link_libraries(test_fsi PRIVATE valvesim_fsi_accel valvesim_fsi_interface GTest::gtest_main)
gtest_discover_tests(test_fsi TEST_PREFIX "fsi." PROPERTIES LABELS unit)
