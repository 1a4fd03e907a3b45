# Unit tests of valvesim_preprocess: synthetic anatomy and clouds, point-cloud files,
# patient.yaml.
add_executable(test_preprocess valve_anatomy_test.cpp synthetic_cloud_test.cpp
                               point_cloud_file_test.cpp patient_file_test.cpp)
valvesim_target_defaults(test_preprocess)
target_link_libraries(test_preprocess PRIVATE valvesim_preprocess valvesim_mesh GTest::gtest_main)
gtest_discover_tests(test_preprocess TEST_PREFIX "preprocess." PROPERTIES LABELS unit)
