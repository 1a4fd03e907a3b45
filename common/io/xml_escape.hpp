#pragma once
// valvesim::io — escaping text for XML (the .pvd / .xdmf writers, the reports' SVG).
#include <string>

namespace valvesim::io {

/// Escapes & < > " ' for XML text and attribute values.
std::string xml_escape(const std::string& s);

}  // namespace valvesim::io
