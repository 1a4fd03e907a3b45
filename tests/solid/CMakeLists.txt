add_executable(test_solid_unit test_materials.cpp test_element.cpp test_solid_case.cpp
                               test_dynamic_integrator.cpp)
valvesim_target_defaults(test_solid_unit)
target_link_libraries(test_solid_unit PRIVATE valvesim_solid valvesim_solid_case valvesim_config valvesim_io GTest::gtest_main)
target_compile_definitions(test_solid_unit PRIVATE VALVESIM_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
gtest_discover_tests(test_solid_unit TEST_PREFIX "solid." DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS unit)

# The verification cases of `valvesim verify solid`, one CTest test each (label
# verification), at CI sizes; `valvesim verify solid --full` runs the full sizes.
foreach(case patch-membrane patch-bending simo-rifai-distortion sze-cantilever-shear
        sze-cantilever-moment sze-slit-annular-plate pinched-hemisphere-linear
        thin-cantilever-aspect-75 csm1 csm3 cantilever-frequency fung-homogeneous)
  add_test(NAME verify.solid.${case}
           COMMAND valvesim --log-level warn verify solid --case ${case})
  set_tests_properties(verify.solid.${case} PROPERTIES LABELS verification TIMEOUT 600)
endforeach()
