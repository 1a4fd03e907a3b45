#include "pipeline/verify_command.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "common/core/error.hpp"
#include "common/io/atomic_file.hpp"
#include "pipeline/process.hpp"
#include "preprocess/verify/preprocess_verification.hpp"
#include "solver/fluid/verify/fluid_verification.hpp"
#include "solver/fluid/verify/ib_verification.hpp"
#include "solver/fsi/verify/fsi_verification.hpp"
#include "solver/solid/verify/solid_verification.hpp"

namespace valvesim {

std::vector<SuiteInfo> verification_suites() {
  return {{"solid", solid::solid_verification_cases(), solid::run_solid_verification},
          {"fluid", fluid::fluid_verification_cases(), fluid::run_fluid_verification},
          {"ib", fluid::ib_verification_cases(), fluid::run_ib_verification},
          {"fsi", fsi::fsi_verification_cases(), fsi::run_fsi_verification},
          {"preprocess", preprocess::preprocess_verification_cases(),
           preprocess::run_preprocess_verification}};
}

int run_verify(const std::string& suite, const VerifyOptions& options,
               const std::string& json_file) {
  const auto suites = verification_suites();
  const SuiteInfo* found = nullptr;
  std::string names;
  for (const auto& s : suites) {
    names += (names.empty() ? "" : ", ") + s.name;
    if (s.name == suite) found = &s;
  }
  if (!found)
    throw Error("unknown verification suite", {.field = "SUITE", .value = suite},
                "use one of: " + names);
  const auto records = found->run(options);
  int passed = 0, failed = 0;
  for (const auto& r : records) {
    if (!r.informational) (r.pass ? passed : failed)++;
  }
  // Under mpirun every rank computes the same records; rank 0 reports them.
  if (!is_root_process()) return failed == 0 ? 0 : 1;
  passed = failed = 0;
  std::printf("%-28s %-70s %14s %14s %10s %10s  %s\n", "case", "quantity", "measured", "reference",
              "rel.error", "tolerance", "result");
  for (const auto& r : records) {
    const char* verdict = r.informational ? "info" : (r.pass ? "PASS" : "FAIL");
    std::printf("%-28s %-70s %14.7g %14.7g %10.3e %10.3e  %s\n", r.name.c_str(), r.quantity.c_str(),
                r.value, r.reference, r.rel_error, r.tolerance, verdict);
    if (r.informational) continue;
    (r.pass ? passed : failed)++;
  }
  std::printf("\n%s: %d passed, %d failed%s\n", suite.c_str(), passed, failed,
              options.full ? " (full sizes)" : " (CI sizes; --full for the full benchmark sizes)");
  if (!json_file.empty()) {
    nlohmann::json j;
    j["suite"] = suite;
    j["full"] = options.full;
    j["cases"] = nlohmann::json::array();
    for (const auto& r : records) {
      nlohmann::json c = {{"name", r.name},
                          {"quantity", r.quantity},
                          {"value", r.value},
                          {"reference", r.reference},
                          {"tolerance", r.tolerance},
                          {"rel_error", r.rel_error},
                          {"pass", r.informational ? true : r.pass},
                          {"source", r.source},
                          {"informational", r.informational}};
      j["cases"].push_back(c);
    }
    j["passed"] = passed;
    j["failed"] = failed;
    io::write_text_atomic(json_file, j.dump(2) + "\n");
    std::printf("wrote %s\n", json_file.c_str());
  }
  return failed == 0 ? 0 : 1;
}

}  // namespace valvesim
