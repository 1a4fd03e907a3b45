#pragma once
// Case-file parameters: a case file may contain markers ${name:default} (e.g.
// `nx: ${nx:16}`), replaced by a value given on the command line
// (`valvesim case file.yaml --set nx=32`) or by the default. Verification suites
// use this to sweep one case file over mesh sizes or distortions.
#include <map>
#include <string>

namespace valvesim {

/// Replaces every ${name:default} in text. Throws Error naming the file and line
/// for a malformed marker, and for an override whose name appears in no marker.
std::string substitute_parameters(const std::string& text,
                                  const std::map<std::string, std::string>& overrides,
                                  const std::string& source);

/// Reads a file and substitutes its parameters (Error naming the file if unreadable).
std::string read_case_text(const std::string& path,
                           const std::map<std::string, std::string>& overrides);

}  // namespace valvesim
