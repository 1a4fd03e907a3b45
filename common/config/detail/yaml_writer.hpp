#pragma once
// Minimal YAML writer for describe() and resolved_yaml(): block maps and lists with
// aligned trailing comments, scalars quoted only when a reader could misread them.
// Internal to valvesim_config.
#include <string>
#include <vector>

#include "common/config/schema.hpp"

namespace valvesim::config::detail {

/// `text` as a YAML scalar: plain when it is safe ("fung", "mesh/leaflet.msh"), otherwise
/// double-quoted with escapes.
std::string yaml_scalar(const std::string& text);

/// A stored value as YAML: reals in shortest round-trip form, vectors in flow style.
std::string yaml_value(const Value& value);

class YamlLines {
 public:
  /// Adds "key: value" at `indent` spaces with an optional trailing comment. With
  /// `comment_column` >= 0 the line is commented out: "# " is inserted at that column
  /// and the text keeps its indentation behind it, so deleting the "# " of a block gives
  /// valid YAML.
  void add(int indent, std::string text, std::string comment = {}, int comment_column = -1);
  /// Turns the first uncommented line from index `first` on (the first line if all are
  /// commented) into a list item: "- " replaces the two spaces of indentation before it.
  void mark_item(std::size_t first);
  std::size_t size() const { return lines_.size(); }
  /// Renders with comments aligned at one column (capped so long lines do not push it).
  std::string render(std::size_t max_comment_column = 48) const;

 private:
  struct Line {
    int indent;
    std::string text;
    std::string comment;
    int comment_column;
  };
  std::vector<Line> lines_;
};

}  // namespace valvesim::config::detail
