#pragma once
// valvesim::synth — the synthetic-patient specification (`valvesim synth --spec FILE`).
//
// Every key is declared once in synth_schema() with its default, range, unit and the
// source of the default; `valvesim synth --print-defaults` prints them. Lengths are
// written with a unit ("25 mm"; a bare number is metres, as everywhere in valvesim) and
// are used in mm, the unit of the patient files synth writes.
#include <filesystem>
#include <map>
#include <string>

#include "common/config/node.hpp"
#include "common/config/schema.hpp"
#include "preprocess/synth/synthetic_cloud.hpp"
#include "preprocess/synth/valve_anatomy.hpp"

namespace valvesim::synth {

struct SynthSpec {
  std::string id;
  AnatomyParameters anatomy;
  CloudParameters cloud;
  std::string cloud_format = "ply";  ///< ply or csv
  std::string resolved_yaml;         ///< the full specification, for the patient folder
};

const config::Schema& synth_schema();

/// Reads a specification (an empty path = all defaults) and applies the command-line
/// overrides `type` and `seed` when non-empty. Errors name the file, line and key.
SynthSpec read_synth_spec(const std::filesystem::path& path,
                          const std::map<std::string, std::string>& overrides = {});

/// The same from YAML text (tests); `source` names it in messages.
SynthSpec parse_synth_spec(const std::string& yaml, const std::string& source,
                           const std::map<std::string, std::string>& overrides = {});

}  // namespace valvesim::synth
