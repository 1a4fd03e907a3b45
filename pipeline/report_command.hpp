#pragma once
// `valvesim report PATIENT_DIR`: the report stage (docs/report.md).
#include <string>

namespace valvesim {

int run_report_command(const std::string& patient_folder);

}  // namespace valvesim
