# libFuzzer targets (clang only; `cmake --preset fuzz`, fuzz/README.md): the point-cloud
# readers (one target per format we parse ourselves or through CGAL: .ply, .csv, .stl) and
# the YAML loader with the patient-file checks. Every valvesim library in this build is
# compiled with -fsanitize=fuzzer-no-link plus AddressSanitizer and UBSan
# (cmake/ValvesimWarnings.cmake). CTest runs each target for VALVESIM_FUZZ_SECONDS from the
# seed corpus in fuzz/corpus/ (label fuzz); a finding is written to
# build/fuzz/fuzz/crash-<target>-* and fails the test.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "VALVESIM_FUZZ=ON needs clang (libFuzzer): use `cmake --preset fuzz` "
                      "(CMAKE_CXX_COMPILER=clang++), found ${CMAKE_CXX_COMPILER_ID}")
endif()
set(VALVESIM_FUZZ_SECONDS 60 CACHE STRING "seconds each fuzz target runs in its CTest smoke test")

function(valvesim_fuzz_target name source corpus)
  add_executable(${name} ${source})
  valvesim_target_defaults(${name})
  target_link_libraries(${name} PRIVATE valvesim_preprocess_io valvesim_core)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus-${name})
  file(MAKE_DIRECTORY ${work})
  # The first folder collects new inputs; the seeds stay read-only in the source tree.
  add_test(NAME fuzz.${name}
           COMMAND ${name} -max_total_time=${VALVESIM_FUZZ_SECONDS} -timeout=30 -rss_limit_mb=4096
                   -max_len=65536 -seed=1 -print_final_stats=1
                   -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/crash-${name}- ${work}
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus})
  math(EXPR timeout "${VALVESIM_FUZZ_SECONDS} + 120")
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT ${timeout})
endfunction()

foreach(format ply csv stl)
  valvesim_fuzz_target(fuzz_point_cloud_${format} fuzz_point_cloud.cpp ${format})
  target_compile_definitions(fuzz_point_cloud_${format} PRIVATE VALVESIM_FUZZ_EXTENSION=".${format}")
endforeach()
valvesim_fuzz_target(fuzz_patient_yaml fuzz_patient_yaml.cpp patient)
