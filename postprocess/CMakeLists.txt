# valvesim_postprocess: valve metrics (orifice area and shape, EOA, Reynolds number, events
# in time series); reports and cohort statistics follow (issues 7-8). Physics only: no I/O.
add_library(valvesim_postprocess
  metrics/flow_metrics.cpp
  metrics/jet.cpp
  metrics/leaflet_stress.cpp
  metrics/orifice.cpp
  metrics/time_series.cpp)
valvesim_target_defaults(valvesim_postprocess)
target_link_libraries(valvesim_postprocess PUBLIC valvesim_core valvesim_mesh Eigen3::Eigen)
