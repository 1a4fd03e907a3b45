# valvesim_io: result writers and readers (.vtu, .pvd, .h5, .csv), atomic file output.
# VTK and HDF5 stay PRIVATE: no public header includes them (compile time, and the
# two HDF5 flavours on Debian must never meet in one translation unit of ours).
add_library(valvesim_io
  atomic_file.cpp
  checksum.cpp
  csv_writer.cpp
  hdf5_file.cpp
  pvd_writer.cpp
  vtk_points.cpp
  vtu_writer.cpp
  xml_text.cpp
  xdmf_writer.cpp)
valvesim_target_defaults(valvesim_io)
target_link_libraries(valvesim_io
  PUBLIC valvesim_core
  PRIVATE ${VALVESIM_VTK_IO} HDF5::HDF5 MPI::MPI_CXX)  # parallel HDF5's headers include mpi.h
vtk_module_autoinit(TARGETS valvesim_io MODULES ${VALVESIM_VTK_IO})
