#pragma once
// Reading case files: YAML in, a validated config::Node out.
//
// Every problem is reported as valvesim::Error naming the file, the 1-based line, the
// dotted field path, the value as written and the fix: YAML syntax errors, unknown keys
// (with the nearest valid key and the list of valid ones), wrong types, values out of
// range or not among the allowed ones, wrong vector lengths, missing required keys, a
// value where a section is expected, non-finite reals, and keys given twice.
#include <string>

#include "common/config/node.hpp"
#include "common/config/schema.hpp"

namespace valvesim::config {

/// Reads and validates the YAML file at `path`; messages name `path`.
Node parse_file(const std::string& path, const Schema& schema);

/// Validates YAML text; messages name `source_name` as the file.
Node parse_string(const std::string& yaml, const Schema& schema,
                  const std::string& source_name = "<string>");

}  // namespace valvesim::config
