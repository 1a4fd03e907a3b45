# preprocess/: the first pipeline stage: the synthetic-anatomy generator (`valvesim synth`),
# labelled point-cloud files, patient.yaml, cleaning, valve frame, leaflet B-spline fits and
# the verification suite, and the gmsh CAD/meshes (mesh/valve_mesh.cpp includes gmsh.h). CGAL stays PRIVATE (io/point_cloud_file.cpp,
# clean/point_cloud_cleaning.cpp and verify/surface_distance.cpp include it).
# The patient's input files (labelled point clouds, 3D Slicer markups, patient.yaml): a
# small library of its own, so that the fuzz targets (fuzz/) build without the stage.
add_library(valvesim_preprocess_io
  io/markups_file.cpp
  io/point_cloud_file.cpp
  patient_file.cpp)
valvesim_target_defaults(valvesim_preprocess_io)
target_link_libraries(valvesim_preprocess_io
  PUBLIC valvesim_core valvesim_config Eigen3::Eigen
  PRIVATE valvesim_io valvesim_mesh CGAL::CGAL yaml-cpp nlohmann_json::nlohmann_json)

add_library(valvesim_preprocess
  clean/point_cloud_cleaning.cpp
  fit/bspline_surface.cpp
  fit/leaflet_fit.cpp
  fit/root_fit.cpp
  frame/valve_frame.cpp
  mesh/valve_mesh.cpp
  preprocess_stage.cpp
  synth/valve_anatomy.cpp
  verify/preprocess_verification.cpp
  verify/surface_distance.cpp
  synth/synthetic_cloud.cpp
  synth/synth_spec.cpp
  synth/synthetic_patient.cpp)
valvesim_target_defaults(valvesim_preprocess)
target_link_libraries(valvesim_preprocess
  PUBLIC valvesim_preprocess_io valvesim_core valvesim_config valvesim_mesh Eigen3::Eigen
  PRIVATE valvesim_io valvesim::gmsh CGAL::CGAL yaml-cpp nlohmann_json::nlohmann_json)
