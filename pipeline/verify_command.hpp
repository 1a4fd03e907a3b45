#pragma once
// `valvesim verify SUITE [--full] [--json FILE] [--case NAME]`.
#include <string>
#include <vector>

#include "common/core/verification.hpp"

namespace valvesim {

/// Suites known to this build, with their case names.
std::vector<SuiteInfo> verification_suites();

/// Runs a suite, prints the table, writes JSON if requested; returns the exit code
/// (0 all passed, 1 some failed).
int run_verify(const std::string& suite, const VerifyOptions& options,
               const std::string& json_file);

}  // namespace valvesim
