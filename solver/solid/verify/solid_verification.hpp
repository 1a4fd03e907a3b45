#pragma once
// `valvesim verify solid`: the structural benchmarks of reference/benchmarks.md
// sections 1 and 4.1, run from the case files in data/verify/solid through the
// same case reader users have, each compared with its published reference.
#include <string>
#include <vector>

#include "common/core/verification.hpp"

namespace valvesim::solid {

/// Case names in run order.
std::vector<std::string> solid_verification_cases();

/// Runs all cases (or options.only) and returns one record per checked quantity.
std::vector<VerificationRecord> run_solid_verification(const VerifyOptions& options);

}  // namespace valvesim::solid
