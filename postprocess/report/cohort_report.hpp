#pragma once
// valvesim::postprocess — the cohort comparison (`valvesim cohort`, docs/cohort.md): the
// summary metrics of each patient's report/metrics.json by group, group summaries with 95 %
// confidence intervals, Mann-Whitney U tests with effect sizes between two groups, and the
// files cohort.csv, cohort.h5 and cohort.html. Reads the patients' report files only.
#include <filesystem>
#include <string>
#include <vector>

namespace valvesim::postprocess {

struct CohortPatient {
  std::filesystem::path folder;
  std::string group;
  std::string status = "ok";  ///< ok, or failed (then `reason`)
  std::string reason;
};

/// The metrics compared by default (summary keys of metrics.json; docs/report.md).
const std::vector<std::string>& default_cohort_metrics();

/// Writes OUTPUT/cohort.csv, cohort.h5 and cohort.html (staged) for `patients` (each with
/// its report/metrics.json unless it failed; a patient without one is listed as failed with
/// the reason). Returns the number of patients with a report.
int write_cohort_report(const std::filesystem::path& output, const std::string& name,
                        std::vector<CohortPatient> patients,
                        const std::vector<std::string>& metrics);

}  // namespace valvesim::postprocess
