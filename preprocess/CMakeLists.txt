# preprocess/: the first pipeline stage. So far: the synthetic-anatomy generator
# (`valvesim synth`), labelled point-cloud files and the patient.yaml reader. CGAL stays
# PRIVATE (only io/point_cloud_file.cpp includes it).
add_library(valvesim_preprocess
  clean/point_cloud_cleaning.cpp
  frame/valve_frame.cpp
  io/point_cloud_file.cpp
  patient_file.cpp
  preprocess_stage.cpp
  synth/valve_anatomy.cpp
  verify/preprocess_verification.cpp
  synth/synthetic_cloud.cpp
  synth/synth_spec.cpp
  synth/synthetic_patient.cpp)
valvesim_target_defaults(valvesim_preprocess)
target_link_libraries(valvesim_preprocess
  PUBLIC valvesim_core valvesim_config valvesim_mesh Eigen3::Eigen
  PRIVATE valvesim_io CGAL::CGAL yaml-cpp nlohmann_json::nlohmann_json)
