# Unit tests of the solve stage's set-up (solver/valve): the valve-frame mapping and the
# generated case on a geometry with known answers.
add_executable(test_valve valve_case_test.cpp)
valvesim_target_defaults(test_valve)
target_link_libraries(test_valve PRIVATE valvesim_valve valvesim_mesh yaml-cpp GTest::gtest_main)
gtest_discover_tests(test_valve TEST_PREFIX "valve." DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
