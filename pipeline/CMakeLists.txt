# pipeline/: the valvesim command. CLI11 is included in main.cpp only.
add_library(valvesim_commands verify_command.cpp case_command.cpp synth_command.cpp preprocess_command.cpp
  solve_command.cpp report_command.cpp run_command.cpp
  cohort_command.cpp)
valvesim_target_defaults(valvesim_commands)
target_link_libraries(valvesim_commands PUBLIC valvesim_core
  PRIVATE valvesim_solid_verify valvesim_solid_case valvesim_fluid_verify valvesim_fluid_case valvesim_fsi_case valvesim_fsi_verify valvesim_preprocess valvesim_config valvesim_io yaml-cpp valvesim_valve valvesim_report valvesim_preprocess_io
  valvesim_fluid MPI::MPI_CXX nlohmann_json::nlohmann_json)

add_executable(valvesim main.cpp)
valvesim_target_defaults(valvesim)
target_compile_definitions(valvesim PRIVATE VALVESIM_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
target_link_libraries(valvesim PRIVATE valvesim_commands CLI11::CLI11)
