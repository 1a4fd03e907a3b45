#include "common/mesh/gmsh_session.hpp"

#include <exception>

namespace valvesim::mesh::detail {

std::mutex& gmsh_mutex() {
  static std::mutex m;
  return m;
}

void open_in_gmsh(const std::string& path, const ErrorContext& where, const std::string& fix) {
  try {
    gmsh::open(path);
  } catch (const std::string& msg) {
    throw Error("gmsh cannot read the file: " + msg, where, fix);
  } catch (const std::exception& e) {
    throw Error(std::string("gmsh cannot read the file: ") + e.what(), where, fix);
  }
}

std::string element_name(int type) {
  std::string name;
  int dim = 0, order = 0, num_nodes = 0, num_primary = 0;
  std::vector<double> local;
  gmsh::model::mesh::getElementProperties(type, name, dim, order, num_nodes, local, num_primary);
  return name + " (gmsh type " + std::to_string(type) + ")";
}

std::size_t element_count(int type) {
  std::vector<std::size_t> tags, nodes;
  gmsh::model::mesh::getElementsByType(type, tags, nodes);
  return tags.size();
}

std::string describe_elements(const std::vector<int>& types) {
  if (types.empty()) return "no elements at all";
  std::string out;
  for (int t : types) {
    if (!out.empty()) out += ", ";
    out += std::to_string(element_count(t)) + " " + element_name(t);
  }
  return out;
}

}  // namespace valvesim::mesh::detail
