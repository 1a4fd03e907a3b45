# solver/valve: the solve stage's set-up (valve_case.hpp): a coupled valve-opening case from a
# patient's geometry/ folder, in the valve frame. Writes the case file and the mapped meshes;
# the case runs through solver/fsi like any other.
add_library(valvesim_valve valve_case.cpp)
valvesim_target_defaults(valvesim_valve)
target_link_libraries(valvesim_valve PUBLIC valvesim_mesh Eigen3::Eigen
                      PRIVATE valvesim_grid valvesim_io yaml-cpp fmt::fmt)
