#pragma once
// `valvesim cohort COHORT.yaml`: many patients and their group comparison (docs/cohort.md).
// Each patient runs as `valvesim run` (a local job, at most --jobs at once, or a Slurm job
// array written for the user to submit); a failing patient is reported, not fatal. Writes
// cohort/<name>/cohort.csv, cohort.h5 and cohort.html.
#include <optional>
#include <string>

namespace valvesim {

struct CohortCommandOptions {
  int jobs = 0;                    ///< patients at once (0: cores / ranks per patient)
  bool slurm = false;              ///< write cohort.slurm instead of running
  bool collect = false;            ///< only build the comparison from the patients' reports
  std::string fidelity;            ///< overrides the cohort file's run.fidelity
  std::optional<double> end_time;  ///< overrides run.end_time [s]
  std::string output;              ///< default cohort/<name>
  std::string executable;          ///< this program
};

int run_cohort_command(const std::string& cohort_file, const CohortCommandOptions& options);

}  // namespace valvesim
