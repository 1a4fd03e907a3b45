#pragma once
// The main() body of the GoogleTest programs that run under mpiexec (CTest label mpi):
// MPI and PETSc are set up once, every rank runs every case (the cases are collective and
// reduce their verdicts over the ranks, so all ranks pass or fail together), and only rank 0
// prints.
#include <gtest/gtest.h>
#include <mpi.h>

#include "solver/fluid/fluid_solver.hpp"

namespace valvesim::test {

inline int run_all_tests_on_every_rank(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  fluid::ensure_petsc(&argc, &argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank != 0) {
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  return RUN_ALL_TESTS();
}

}  // namespace valvesim::test
