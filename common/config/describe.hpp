#pragma once
// Writing configurations back out as YAML.
//
// describe(): the documentation of a schema as a YAML document — every key with its
// default as the value (or <required> / <optional>) and a trailing comment with its type,
// range or allowed values, unit and help; the keys of each one_of alternative follow as
// commented blocks. `valvesim case --print-defaults` prints it.
//
// resolved_yaml(): the full configuration actually used — input plus defaults, values in
// SI units — to be written beside the results. Parsing it with the same schema gives
// the same values.
#include <string>

#include "common/config/node.hpp"
#include "common/config/schema.hpp"

namespace valvesim::config {

std::string describe(const Schema& schema);

std::string resolved_yaml(const Node& node);

}  // namespace valvesim::config
