add_subdirectory(solid)
add_subdirectory(grid)
add_subdirectory(ib)
add_subdirectory(fluid)
