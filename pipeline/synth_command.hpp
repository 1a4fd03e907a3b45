#pragma once
// `valvesim synth FOLDER [--spec FILE] [--type T] [--seed N] [--force]` and
// `valvesim synth --print-defaults`.
#include <map>
#include <string>

namespace valvesim {

/// Every key of the synthetic-patient specification with its default, unit and help.
std::string synth_spec_defaults();

/// Writes a synthetic patient; returns the exit code. `overrides` holds the command
/// line's type and seed ("type" -> "bav").
int run_synth(const std::string& folder, const std::string& spec_file,
              const std::map<std::string, std::string>& overrides, bool replace);

}  // namespace valvesim
