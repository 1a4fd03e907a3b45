#pragma once
// `valvesim run PATIENT_DIR`: the whole pipeline for one patient (docs/run.md):
// preprocess -> solve -> report. A stage whose inputs (content checksums of its input
// files, its settings and the software version) are those recorded when it last finished
// is skipped; a solve that was interrupted resumes from its last checkpoint. The record is
// PATIENT/.valvesim/stages.yaml.
#include <optional>
#include <string>

namespace valvesim {

struct RunCommandOptions {
  std::string from;                ///< "", preprocess, solve or report: rerun from this stage
  int ranks = 1;                   ///< > 1: the solve runs under `mpirun -np ranks`
  std::string fidelity;            ///< overrides patient.yaml solve.fidelity
  std::optional<double> end_time;  ///< overrides solve.end_time [s]
  bool dry_run = false;            ///< print what would run and its estimated cost
  std::string executable;          ///< this program (for mpirun)
};

int run_pipeline_command(const std::string& patient_folder, const RunCommandOptions& options);

}  // namespace valvesim
