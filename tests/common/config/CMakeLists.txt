# Unit tests of valvesim_config: units, schema declaration, validation errors, one_of,
# lists, describe() and resolved_yaml() round trips.
add_executable(test_config
  units_test.cpp
  schema_test.cpp
  parse_test.cpp
  errors_test.cpp
  one_of_list_test.cpp
  describe_test.cpp)
valvesim_target_defaults(test_config)
target_link_libraries(test_config PRIVATE valvesim_config GTest::gtest_main)
gtest_discover_tests(test_config DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS unit)
