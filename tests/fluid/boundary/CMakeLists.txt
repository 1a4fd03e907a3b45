# Unit tests of valvesim_fluid_boundary: waveforms, profile tables, the Windkessel outlet.
add_executable(test_fluid_boundary test_waveform.cpp test_profile_table.cpp test_windkessel.cpp)
valvesim_target_defaults(test_fluid_boundary)
target_link_libraries(test_fluid_boundary PRIVATE valvesim_fluid_boundary GTest::gtest_main)
gtest_discover_tests(test_fluid_boundary DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS unit)
