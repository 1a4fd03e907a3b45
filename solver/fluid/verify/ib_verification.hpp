#pragma once
// `valvesim verify ib`: the immersed-boundary benchmarks (reference/benchmarks.md section 3
// and the checks of the immersed-boundary issue), run from the case files in
// data/verify/ib through the same fluid case reader users have.
#include <string>
#include <vector>

#include "common/core/verification.hpp"

namespace valvesim::fluid {

/// Case names in run order.
std::vector<std::string> ib_verification_cases();

/// Runs all cases (or options.only) and returns one record per checked quantity.
std::vector<VerificationRecord> run_ib_verification(const VerifyOptions& options);

}  // namespace valvesim::fluid
