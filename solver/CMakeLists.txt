add_subdirectory(solid)
