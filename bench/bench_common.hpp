#pragma once
// Shared helpers of the benchmarks (communicator default: MPI_COMM_WORLD, which is
// PETSc's world in these programs) (bench/*.cpp): statistics over repeats, reductions and
// timing over the MPI ranks, and the CPU share that tells whether other programs took the
// cores while a benchmark ran.
#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <exception>
#include <vector>

#include "common/core/error.hpp"

namespace valvesim::bench {

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

inline double max_over_ranks(double v, MPI_Comm comm = MPI_COMM_WORLD) {
  double out = 0;
  MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_MAX, comm);
  return out;
}

inline double sum_over_ranks(double v, MPI_Comm comm = MPI_COMM_WORLD) {
  double out = 0;
  MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_SUM, comm);
  return out;
}

/// Wall time of f on the slowest rank of comm, all ranks starting together.
template <class F>
double timed(F&& f, MPI_Comm comm = MPI_COMM_WORLD) {
  MPI_Barrier(comm);
  const double t0 = MPI_Wtime();
  f();
  return max_over_ranks(MPI_Wtime() - t0, comm);
}

/// Share of the wall time since construction that this process spent on a CPU. Well below
/// 1 means other programs took the cores, so the times are not the machine's (MPI waits
/// spin, so waiting for a peer rank still counts as CPU).
class CpuShare {
 public:
  CpuShare() : cpu0_(std::clock()), wall0_(std::chrono::steady_clock::now()) {}
  double value() const {
    const double cpu = static_cast<double>(std::clock() - cpu0_) / CLOCKS_PER_SEC;
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
    return cpu / std::max(wall, 1e-9);
  }
  double min_over_ranks(MPI_Comm comm) const {
    const double share = value();
    double out = 0;
    MPI_Allreduce(&share, &out, 1, MPI_DOUBLE, MPI_MIN, comm);
    return out;
  }

 private:
  std::clock_t cpu0_;
  std::chrono::steady_clock::time_point wall0_;
};

inline constexpr double kBusyShare = 0.9;

/// The body of a benchmark's main(): runs run(argc, argv, rank, ranks) on the ranks of comm
/// (MPI and PETSc already initialised by the caller), prints an error with its rank, and
/// aborts the other ranks when one fails (they may wait in a collective call).
template <class Run>
int guarded_main(int argc, char** argv, MPI_Comm comm, Run&& run) {
  int rank = 0, ranks = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &ranks);
  try {
    return run(argc, argv, rank, ranks);
  } catch (const Error& e) {
    std::fprintf(stderr, "[rank %d] %s\n", rank,
                 format_error(e.problem(), e.where(), e.fix()).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "[rank %d] %s\n", rank, e.what());
  }
  if (ranks == 1) return 1;
  MPI_Abort(comm, 1);
  return 1;
}

}  // namespace valvesim::bench
