#pragma once
// `valvesim case FILE.yaml [--set name=value ...]` and `valvesim case --print-defaults`.
#include <map>
#include <string>

namespace valvesim {

/// Schema listing of every case-file key with defaults, units and help.
std::string case_file_defaults();

/// Runs a case file; returns the exit code.
int run_case(const std::string& file, const std::map<std::string, std::string>& parameters,
             const std::string& output_folder);

}  // namespace valvesim
