#pragma once
// Internal to valvesim_io: the little XML the .pvd and .xdmf writers need to write and to
// read back their own files (escaping, tag attributes, line numbers for errors).
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/io/xml_escape.hpp"

namespace valvesim::io::detail {

using XmlAttributes = std::vector<std::pair<std::string, std::string>>;

using io::xml_escape;
/// Undoes xml_escape (the five predefined entities; anything else is kept as written).
std::string xml_unescape(const std::string& s);
/// 1-based line of position `pos` in `text`.
int line_of(const std::string& text, std::size_t pos);
/// The name="value" (or name='value') pairs of a tag body, the text between the element
/// name and '>'; nullopt when the body is malformed.
std::optional<XmlAttributes> parse_xml_attributes(const std::string& body);

}  // namespace valvesim::io::detail
