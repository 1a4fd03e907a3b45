# Unit tests of valvesim_postprocess: valve metrics on shapes and flows with known answers.
add_executable(test_postprocess cohort_statistics_test.cpp metrics_test.cpp svg_plot_test.cpp)
valvesim_target_defaults(test_postprocess)
target_link_libraries(test_postprocess PRIVATE valvesim_postprocess GTest::gtest_main)
gtest_discover_tests(test_postprocess TEST_PREFIX "postprocess." DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS unit)

# The report stage (valvesim_report): free-edge ordering on a mesh with a known edge.
add_executable(test_report valve_report_test.cpp)
valvesim_target_defaults(test_report)
target_link_libraries(test_report PRIVATE valvesim_report valvesim_mesh GTest::gtest_main)
gtest_discover_tests(test_report TEST_PREFIX "postprocess." DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS unit)
