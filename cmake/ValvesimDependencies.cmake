# Every dependency comes from Debian 12's packages; cmake/install-deps.sh installs
# them all. A missing one stops configuration with the package to install.
include(FindPackageHandleStandardArgs)
find_package(PkgConfig REQUIRED)

macro(valvesim_require found what package)
  if(NOT ${found})
    message(FATAL_ERROR
      "valvesim needs ${what}, which was not found.\n"
      "Install it with:  sudo apt-get install ${package}\n"
      "or run  bash cmake/install-deps.sh  to install every dependency at once.")
  endif()
endmacro()

find_package(Eigen3 3.3 QUIET NO_MODULE)
valvesim_require(Eigen3_FOUND "Eigen 3 (linear algebra)" libeigen3-dev)

find_package(yaml-cpp QUIET)
valvesim_require(yaml-cpp_FOUND "yaml-cpp (case files)" libyaml-cpp-dev)

find_package(fmt QUIET)
valvesim_require(fmt_FOUND "fmt (formatting)" libfmt-dev)

find_package(spdlog QUIET)
valvesim_require(spdlog_FOUND "spdlog (logging)" libspdlog-dev)

find_package(CLI11 QUIET)
valvesim_require(CLI11_FOUND "CLI11 (command line)" libcli11-dev)

find_package(nlohmann_json 3 QUIET)
valvesim_require(nlohmann_json_FOUND "nlohmann-json (JSON reports)" nlohmann-json3-dev)

find_package(MPI QUIET COMPONENTS C CXX)
valvesim_require(MPI_FOUND "an MPI implementation" "libopenmpi-dev openmpi-bin")

set(HDF5_PREFER_PARALLEL TRUE)
find_package(HDF5 QUIET COMPONENTS C)
valvesim_require(HDF5_FOUND "HDF5 (result files)" libhdf5-openmpi-dev)

find_package(VTK 9.1 QUIET COMPONENTS CommonCore CommonDataModel IOXML IOLegacy FiltersGeneral
             FiltersGeometry IOImage RenderingCore RenderingOpenGL2)
valvesim_require(VTK_FOUND "VTK 9 (ParaView files, report images)" libvtk9-dev)
# The readers and writers of ParaView files (common/io, common/mesh) ...
set(VALVESIM_VTK_IO VTK::CommonCore VTK::CommonDataModel VTK::IOXML VTK::IOLegacy)
# ... and the report's images (postprocess/report/images.cpp: PNG, off-screen rendering).
set(VALVESIM_VTK_IMAGES ${VALVESIM_VTK_IO} VTK::FiltersGeneral VTK::FiltersGeometry VTK::IOImage
    VTK::RenderingCore VTK::RenderingOpenGL2)

pkg_check_modules(MUPARSER QUIET IMPORTED_TARGET muparser)
valvesim_require(MUPARSER_FOUND "muparser (formulas in case files)" libmuparser-dev)

# PETSc (with hypre) for the flow solver: DMDA grids and KSP solves. PETSc.pc has no MPI
# include path, so targets also link MPI::MPI_CXX (reference/dependencies.md).
pkg_check_modules(PETSC QUIET IMPORTED_TARGET PETSc)
valvesim_require(PETSC_FOUND "PETSc (flow solver)" "petsc-dev libhypre-dev")

# SuiteSparse: UMFPACK (sparse LU, through Eigen's UmfPackSupport) and CHOLMOD.
find_path(UMFPACK_INCLUDE_DIR umfpack.h PATH_SUFFIXES suitesparse)
find_library(UMFPACK_LIBRARY umfpack)
find_library(CHOLMOD_LIBRARY cholmod)
find_library(AMD_LIBRARY amd)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig)
set(VALVESIM_SUITESPARSE_FOUND FALSE)
if(UMFPACK_INCLUDE_DIR AND UMFPACK_LIBRARY AND CHOLMOD_LIBRARY AND AMD_LIBRARY AND SUITESPARSECONFIG_LIBRARY)
  set(VALVESIM_SUITESPARSE_FOUND TRUE)
endif()
valvesim_require(VALVESIM_SUITESPARSE_FOUND "SuiteSparse (UMFPACK/CHOLMOD sparse direct solvers)" libsuitesparse-dev)
add_library(valvesim::suitesparse INTERFACE IMPORTED)
target_include_directories(valvesim::suitesparse INTERFACE ${UMFPACK_INCLUDE_DIR})
target_link_libraries(valvesim::suitesparse INTERFACE ${UMFPACK_LIBRARY} ${CHOLMOD_LIBRARY}
                      ${AMD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})

# CGAL (header-only) for closest-point queries on immersed surfaces (solver/ib). Keep its
# headers in the few .cpp files that need them (reference/dependencies.md: ~10 s per unit).
find_package(CGAL 5.5 QUIET)
valvesim_require(CGAL_FOUND "CGAL 5.5 (computational geometry)" libcgal-dev)

# Boost (header-only parts: Boost.Math's distributions for the cohort statistics in
# postprocess/cohort); Debian's libboost-dev comes with libcgal-dev.
find_package(Boost 1.74 QUIET)
valvesim_require(Boost_FOUND "Boost 1.74 headers (Boost.Math)" libboost-dev)

# gmsh has no CMake config in Debian: header + library as an imported target.
find_path(GMSH_INCLUDE_DIR gmsh.h)
find_library(GMSH_LIBRARY gmsh)
set(VALVESIM_GMSH_FOUND FALSE)
if(GMSH_INCLUDE_DIR AND GMSH_LIBRARY)
  set(VALVESIM_GMSH_FOUND TRUE)
endif()
valvesim_require(VALVESIM_GMSH_FOUND "the gmsh SDK (mesh files)" "libgmsh-dev gmsh")
add_library(valvesim::gmsh INTERFACE IMPORTED)
target_include_directories(valvesim::gmsh INTERFACE ${GMSH_INCLUDE_DIR})
target_link_libraries(valvesim::gmsh INTERFACE ${GMSH_LIBRARY})

if(VALVESIM_BUILD_TESTS)
  find_package(GTest QUIET)
  valvesim_require(GTest_FOUND "GoogleTest" libgtest-dev)
  include(GoogleTest)
endif()
