#include "pipeline/synth_command.hpp"

#include "common/config/describe.hpp"
#include "common/core/error.hpp"
#include "preprocess/synth/synth_spec.hpp"
#include "preprocess/synth/synthetic_patient.hpp"
#include "valvesim/version.hpp"

namespace valvesim {

std::string synth_spec_defaults() {
  return "# valvesim " + std::string(kVersion) +
         " synthetic-patient specification (`valvesim synth FOLDER --spec FILE`): every key\n"
         "# with its default, type, range, unit and help. Lengths take units (\"25 mm\"; a "
         "bare number is metres),\n# angles too (\"160 deg\"; a bare number is radians).\n" +
         config::describe(synth::synth_schema());
}

int run_synth(const std::string& folder, const std::string& spec_file,
              const std::map<std::string, std::string>& overrides, bool replace) {
  if (folder.empty()) {
    throw Error("no patient folder given", {.field = "FOLDER"},
                "run `valvesim synth FOLDER [--type tav|bav|bhv] [--seed N]`, or "
                "`valvesim synth --print-defaults` for the specification");
  }
  const synth::SynthSpec spec = synth::read_synth_spec(spec_file, overrides);
  synth::write_synthetic_patient(folder, spec, replace);
  return 0;
}

}  // namespace valvesim
