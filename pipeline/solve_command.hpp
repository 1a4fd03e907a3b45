#pragma once
// `valvesim solve PATIENT_DIR`: the solve stage (docs/solve.md). Builds the coupled
// valve-opening case from geometry/ and patient.yaml's `solve:` section into PATIENT/solve/
// (case.yaml with the lumen and leaflet meshes in the valve frame) and runs it into
// PATIENT/results/. A fresh solve moves an existing results/ to results.previous/ first;
// a finished one writes results/solve.complete (the case's checksum).
#include <optional>
#include <string>

#include "preprocess/patient_file.hpp"
#include "solver/valve/valve_case.hpp"

namespace valvesim {

struct SolveCommandOptions {
  std::string fidelity;            ///< overrides patient.yaml solve.fidelity when not empty
  std::optional<double> end_time;  ///< overrides solve.end_time [s]
  bool dry_run = false;            ///< write solve/ and print the case's size; do not run it
  /// Continue from results/checkpoint.h5 when the case is the one that wrote it (the same
  /// solve/case.yaml text); otherwise start afresh.
  bool resume = false;
};

/// The case settings of patient.yaml's `solve:` section with the command line's fidelity
/// and end time over them (the solve stage's and `valvesim run --dry-run`'s).
valve::ValveCaseSettings solve_settings(const preprocess::SolveSection& solve,
                                        const SolveCommandOptions& options);

int run_solve_command(const std::string& patient_folder, const SolveCommandOptions& options);

}  // namespace valvesim
