# solver/ib: immersed boundaries on the Cartesian grid: level sets of surfaces (closest-point
# queries on a CGAL AABB tree). CGAL stays PRIVATE: only level_set.cpp includes it. Depends on
# the grid-independent mesh types only, not on solver/fluid.
add_library(valvesim_ib level_set.cpp immersed_boundary.cpp traction.cpp)
valvesim_target_defaults(valvesim_ib)
target_link_libraries(valvesim_ib PUBLIC valvesim_mesh Eigen3::Eigen PRIVATE CGAL::CGAL)
target_link_libraries(valvesim_ib PUBLIC valvesim_grid)
