# Unit tests of valvesim_preprocess: synthetic anatomy and clouds, point-cloud files,
# patient.yaml.
add_executable(test_preprocess valve_anatomy_test.cpp synthetic_cloud_test.cpp
                               point_cloud_file_test.cpp patient_file_test.cpp
                               valve_frame_test.cpp preprocess_stage_test.cpp
                               leaflet_fit_test.cpp)
valvesim_target_defaults(test_preprocess)
target_link_libraries(test_preprocess PRIVATE valvesim_preprocess valvesim_mesh valvesim_io GTest::gtest_main)
gtest_discover_tests(test_preprocess TEST_PREFIX "preprocess." DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS unit)

# The cases of `valvesim verify preprocess` (label verification), each a few seconds.
foreach(case landmarks-tav landmarks-bav landmarks-bhv landmarks-poses root-tav root-bav root-bhv
             meshes-tav meshes-bav meshes-bhv surfaces-tav surfaces-bav surfaces-bhv
             surfaces-poses)
  add_test(NAME verify.preprocess.${case}
           COMMAND valvesim --log-level warn verify preprocess --case ${case})
  set_tests_properties(verify.preprocess.${case} PROPERTIES LABELS verification TIMEOUT 600)
endforeach()
