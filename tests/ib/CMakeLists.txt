# Unit tests of valvesim_ib: level sets of closed bodies, lumens and thin leaflets.
add_executable(test_ib level_set_test.cpp)
target_sources(test_ib PRIVATE traction_test.cpp immersed_flow_test.cpp)
valvesim_target_defaults(test_ib)
target_link_libraries(test_ib PRIVATE valvesim_ib valvesim_mesh GTest::gtest_main)
target_link_libraries(test_ib PRIVATE valvesim_fluid)
gtest_discover_tests(test_ib TEST_PREFIX "ib." PROPERTIES LABELS unit)
