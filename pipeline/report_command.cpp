#include "pipeline/report_command.hpp"

#include <filesystem>

#include "common/core/error.hpp"
#include "common/core/log.hpp"
#include "postprocess/report/valve_report.hpp"

namespace valvesim {

int run_report_command(const std::string& folder) {
  if (folder.empty()) {
    throw Error("no patient folder given", {.field = "PATIENT_DIR"},
                "run `valvesim report PATIENT_DIR` after `valvesim solve PATIENT_DIR`");
  }
  const postprocess::ValveReport report = postprocess::compute_valve_report(folder);
  log::info("report: patient '{}' ({}), {} solid and {} fluid outputs, {} steps", report.patient_id,
            report.valve_type, report.solid_time.size(), report.fluid_time.size(),
            report.step_time.size());
  for (const auto& row : report.summary_text) log::info("report: {} = {}", row[0], row[1]);
  postprocess::write_valve_report(folder, report);
  return 0;
}

}  // namespace valvesim
