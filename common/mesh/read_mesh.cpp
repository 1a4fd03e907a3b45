#include <algorithm>
#include <cctype>
#include <filesystem>

#include "common/core/error.hpp"
#include "common/mesh/error_context.hpp"
#include "common/mesh/readers.hpp"

namespace valvesim::mesh {

VolumeMesh read_mesh(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".msh") return read_gmsh(path);
  if (ext == ".vtu") return read_vtu_mesh(path);
  if (ext.empty()) ext = "(none)";
  throw Error("unsupported mesh file extension '" + ext + "'", in_file(path),
              "give a gmsh mesh (.msh, format 2.2 or 4) or a VTK XML unstructured grid (.vtu) "
              "of 8-node hexahedra");
}

}  // namespace valvesim::mesh
