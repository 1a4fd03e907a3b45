#pragma once
// `valvesim preprocess PATIENT_DIR`: clean the clouds, find the valve frame and landmarks,
// write PATIENT_DIR/geometry/ (docs/patient-folder.md).
#include <string>

namespace valvesim {

/// Returns the exit code.
int run_preprocess_command(const std::string& patient_folder);

}  // namespace valvesim
