#pragma once
// valvesim::config::Node — the validated, resolved view of one map of a case file.
//
// Every value has been checked against the Schema and converted to SI units; defaults
// are filled in. Accessors are typed: asking for a key the schema does not declare, for
// the wrong type, or for an optional key that was not given (check has() first) is a
// programming error and throws std::logic_error. Problems found later in a value (a node
// set that is not in the mesh) are user errors: throw valvesim::Error with where(key),
// which carries the file, line, dotted field path and the value as written.
//
// Nodes share the resolved tree; they are cheap to copy and immutable.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "common/config/schema.hpp"
#include "common/core/error.hpp"

namespace valvesim::config {

namespace detail {
struct MapData;
struct Entry;
struct NodeAccess;
}  // namespace detail

class Node {
 public:
  double real(const std::string& key) const;  ///< SI units
  long integer(const std::string& key) const;
  bool boolean(const std::string& key) const;
  const std::string& string(const std::string& key) const;
  /// A string key naming an input file: a relative path is taken from the folder of the
  /// file this map was read from (file()). @throws valvesim::Error at where(key) when no
  /// regular file is there.
  std::filesystem::path input_file(const std::string& key) const;
  const std::vector<double>& real_vector(const std::string& key) const;  ///< SI units
  const std::vector<std::string>& string_list(const std::string& key) const;
  Node section(const std::string& key) const;
  std::vector<Node> list(const std::string& key) const;

  /// False only for an `optional` key (or section) that the input left out, and for keys
  /// of one_of alternatives other than the selected one.
  bool has(const std::string& key) const;
  /// True when the input wrote the key; false when it took its default.
  bool given(const std::string& key) const;

  /// Dotted path of this map: "" at the top level, "solid.material", "solid.loads[2]"
  /// (list indices count from 0).
  const std::string& path() const;
  /// Dotted path of a key in this map: "solid.loads[2].value".
  std::string path(const std::string& key) const;
  const std::string& file() const;
  /// 1-based line of this map in the file (0 when unknown, e.g. a defaulted section).
  int line() const;
  /// The selected alternative of this map's one_of ("" when the schema has none).
  const std::string& alternative() const;
  const Schema& schema() const;

  /// Where `key` is: file, line of the key (that of the enclosing map when defaulted),
  /// field path and the value as written. For errors raised by later stages.
  ErrorContext where(const std::string& key) const;
  /// Where this map is.
  ErrorContext where() const;

 private:
  friend struct detail::NodeAccess;
  explicit Node(std::shared_ptr<const detail::MapData> data);
  const detail::Entry& entry(const std::string& key, Kind kind) const;

  std::shared_ptr<const detail::MapData> data_;
};

}  // namespace valvesim::config
