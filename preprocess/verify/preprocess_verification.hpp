#pragma once
// `valvesim verify preprocess`: the preprocess stage on synthetic patients with known
// truth (issue 6), from the specifications in data/verify/preprocess/*.yaml.
#include <string>
#include <vector>

#include "common/core/verification.hpp"

namespace valvesim::preprocess {

std::vector<std::string> preprocess_verification_cases();

std::vector<VerificationRecord> run_preprocess_verification(const VerifyOptions& options);

}  // namespace valvesim::preprocess
