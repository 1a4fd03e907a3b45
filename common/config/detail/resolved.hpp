#pragma once
// The resolved tree behind config::Node: one MapData per validated map, its entries
// holding SI values, defaults filled in, and where each came from. Internal to
// valvesim_config (no yaml-cpp here).
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/config/node.hpp"
#include "common/config/schema.hpp"

namespace valvesim::config::detail {

struct MapData;

struct Entry {
  const Field* field = nullptr;
  bool given = false;  ///< written in the input; false = filled from the default
  int line = 0;        ///< 1-based line of the key in the input, else that of the map
  std::string text;    ///< the value as written (or the default, formatted)
  Value value;         ///< scalars and vectors (SI units)
  std::shared_ptr<const MapData> section;             ///< Kind::section
  std::vector<std::shared_ptr<const MapData>> items;  ///< Kind::list
};

struct MapData {
  std::string file;
  std::string path;  ///< "" for the top level, "solid.loads[2]" below
  int line = 0;      ///< 1-based line where the map is (or would be) written
  std::shared_ptr<const Schema> schema;
  std::string alternative;               ///< selected one_of alternative, "" if none
  std::map<std::string, Entry> entries;  ///< present and defaulted keys only
};

/// Builds Nodes over a resolved tree and reads it back (parser and writers only).
struct NodeAccess {
  static Node make(std::shared_ptr<const MapData> data) { return Node(std::move(data)); }
  static const MapData& data(const Node& node) { return *node.data_; }
};

/// The field declared for `key` in a map of `schema` with `alternative` selected.
const Field* find_field(const Schema& schema, const std::string& alternative,
                        const std::string& key);

}  // namespace valvesim::config::detail
