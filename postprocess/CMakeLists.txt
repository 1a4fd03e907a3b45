# valvesim_postprocess: valve metrics (orifice area and shape, EOA, Reynolds number, events
# in time series, leaflet stress by region), cohort statistics (group summaries with
# confidence intervals, Mann-Whitney U) and the reports' SVG plots; the report and cohort
# writers follow (issues 7-8). No MPI; metrics/ and cohort/ do no I/O.
add_library(valvesim_postprocess
  cohort/statistics.cpp
  metrics/flow_metrics.cpp
  metrics/jet.cpp
  metrics/leaflet_stress.cpp
  metrics/orifice.cpp
  metrics/time_series.cpp
  report/svg_plot.cpp)
valvesim_target_defaults(valvesim_postprocess)
target_link_libraries(valvesim_postprocess PUBLIC valvesim_core valvesim_mesh Eigen3::Eigen
  PRIVATE valvesim_io Boost::headers)

# The report stage (report/valve_report.hpp): reads the solve stage's files, computes the
# metrics over time and writes report/metrics.json, metrics.h5 and report.html.
add_library(valvesim_report report/valve_report.cpp report/cohort_report.cpp report/images.cpp)
valvesim_target_defaults(valvesim_report)
target_link_libraries(valvesim_report PUBLIC valvesim_postprocess valvesim_mesh
  PRIVATE valvesim_io yaml-cpp fmt::fmt nlohmann_json::nlohmann_json ${VALVESIM_VTK_IMAGES})
vtk_module_autoinit(TARGETS valvesim_report MODULES ${VALVESIM_VTK_IMAGES})
