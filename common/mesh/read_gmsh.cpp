// read_gmsh: hexahedral volume meshes through the gmsh API (gmsh.h comes in through the
// internal gmsh_session.hpp, shared with read_surface.cpp).

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <unordered_map>
#include <utility>

#include "common/core/error.hpp"
#include "common/mesh/checks.hpp"
#include "common/mesh/error_context.hpp"
#include "common/mesh/gmsh_session.hpp"
#include "common/mesh/readers.hpp"

namespace valvesim::mesh {
namespace {

using detail::describe_elements;
using detail::element_name;

constexpr int kGmshHex8 = 5;
constexpr int kGmshQuad4 = 3;

int element_dim(int type) {
  std::string name;
  int dim = 0, order = 0, num_nodes = 0, num_primary = 0;
  std::vector<double> local;
  gmsh::model::mesh::getElementProperties(type, name, dim, order, num_nodes, local, num_primary);
  return dim;
}

struct FaceCandidate {
  FaceRef ref;
  std::array<std::int32_t, 4> cycle;  // outward-normal node cycle
};

bool same_orientation(const std::array<std::int32_t, 4>& cycle,
                      const std::array<std::int32_t, 4>& quad) {
  for (int i = 0; i < 4; ++i) {
    if (cycle[i] == quad[0]) return cycle[(i + 1) % 4] == quad[1];
  }
  return false;
}

template <class T>
void sort_unique(std::vector<T>& v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
}

VolumeMesh read_open_model(const std::string& path) {
  const ErrorContext where = in_file(path);
  std::vector<int> types;
  gmsh::model::mesh::getElementTypes(types);
  const bool has_hex = std::find(types.begin(), types.end(), kGmshHex8) != types.end();
  if (!has_hex) {
    throw Error("the file contains no 8-node hexahedra (found " + describe_elements(types) + ")",
                where,
                "the solid solver needs 8-node hexahedra: in gmsh mesh a quadrangle surface "
                "(transfinite, or Mesh.RecombineAll = 1) and extrude it with Layers and "
                "Recombine; if the file has physical groups, gmsh saves only their elements, so "
                "put the volume in a physical group or set Mesh.SaveAll = 1");
  }
  std::vector<int> other_volume;
  for (int t : types) {
    if (t != kGmshHex8 && element_dim(t) == 3) other_volume.push_back(t);
  }
  if (!other_volume.empty()) {
    throw Error("the file has volume elements other than 8-node hexahedra (" +
                    describe_elements(other_volume) + ")",
                where,
                "mesh every volume with first-order hexahedra (Mesh.ElementOrder = 1, "
                "Mesh.RecombineAll = 1 with extruded, recombined layers)");
  }

  std::vector<std::size_t> hex_tags, hex_nodes;
  gmsh::model::mesh::getElementsByType(kGmshHex8, hex_tags, hex_nodes);
  if (hex_tags.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    throw Error("too many hexahedra for 32-bit ids", where, "split the mesh");
  }

  // Compact node numbering: the nodes used by hexahedra, by increasing gmsh tag.
  std::vector<std::size_t> used = hex_nodes;
  sort_unique(used);
  std::unordered_map<std::size_t, std::int32_t> node_id;
  node_id.reserve(used.size());
  for (std::size_t i = 0; i < used.size(); ++i) node_id[used[i]] = static_cast<std::int32_t>(i);

  std::vector<std::size_t> all_tags;
  std::vector<double> coords, param;
  gmsh::model::mesh::getNodes(all_tags, coords, param, -1, -1, false, false);
  VolumeMesh mesh;
  mesh.points.resize(3, static_cast<Eigen::Index>(used.size()));
  std::vector<char> seen(used.size(), 0);
  for (std::size_t i = 0; i < all_tags.size(); ++i) {
    const auto it = node_id.find(all_tags[i]);
    if (it == node_id.end()) continue;
    mesh.points.col(it->second) =
        Eigen::Vector3d(coords[3 * i], coords[3 * i + 1], coords[3 * i + 2]);
    seen[static_cast<std::size_t>(it->second)] = 1;
  }
  if (std::find(seen.begin(), seen.end(), 0) != seen.end()) {
    throw Error("a hexahedron refers to a node that the file does not define", where,
                "regenerate the mesh file with gmsh");
  }

  mesh.hexes.resize(hex_tags.size());
  std::unordered_map<std::size_t, std::int32_t> cell_id;
  cell_id.reserve(hex_tags.size());
  for (std::size_t c = 0; c < hex_tags.size(); ++c) {
    for (int a = 0; a < 8; ++a) mesh.hexes[c][a] = node_id.at(hex_nodes[8 * c + a]);
    cell_id[hex_tags[c]] = static_cast<std::int32_t>(c);
  }

  // Faces of all hexahedra by sorted node ids (interior faces have two candidates).
  std::map<std::array<std::int32_t, 4>, std::vector<FaceCandidate>> faces;
  auto build_faces = [&] {
    if (!faces.empty()) return;
    for (std::size_t c = 0; c < mesh.hexes.size(); ++c) {
      for (std::int8_t f = 0; f < 6; ++f) {
        FaceCandidate cand{{static_cast<std::int32_t>(c), f}, {}};
        for (int a = 0; a < 4; ++a) {
          cand.cycle[a] = mesh.hexes[c][kHexFaceNodes[static_cast<std::size_t>(f)][a]];
        }
        auto key = cand.cycle;
        std::sort(key.begin(), key.end());
        faces[key].push_back(cand);
      }
    }
  };

  gmsh::vectorpair groups;
  gmsh::model::getPhysicalGroups(groups);
  for (const auto& [dim, tag] : groups) {
    std::string name;
    gmsh::model::getPhysicalName(dim, tag, name);
    if (name.empty()) name = "physical_" + std::to_string(tag);
    const std::string group = "physical group '" + name + "' (dimension " + std::to_string(dim) +
                              ", tag " + std::to_string(tag) + ")";
    std::vector<int> entities;
    gmsh::model::getEntitiesForPhysicalGroup(dim, tag, entities);
    if (dim == 3) {
      auto& cells = mesh.cell_sets[name];
      for (int entity : entities) {
        std::vector<std::size_t> etags, enodes;
        gmsh::model::mesh::getElementsByType(kGmshHex8, etags, enodes, entity);
        for (std::size_t e : etags) cells.push_back(cell_id.at(e));
      }
      continue;
    }
    if (dim == 2) {
      build_faces();
      auto& fset = mesh.face_sets[name];
      for (int entity : entities) {
        std::vector<int> etypes;
        std::vector<std::vector<std::size_t>> etags, enodes;
        gmsh::model::mesh::getElements(etypes, etags, enodes, 2, entity);
        for (std::size_t k = 0; k < etypes.size(); ++k) {
          if (etags[k].empty()) continue;
          if (etypes[k] != kGmshQuad4) {
            throw Error(group + " contains " + std::to_string(etags[k].size()) + " " +
                            element_name(etypes[k]) +
                            " elements, which cannot be faces of 8-node hexahedra",
                        where,
                        "mesh the surface with 4-node quadrangles as part of the hexahedral "
                        "volume (recombined, extruded layers)");
          }
          for (std::size_t e = 0; e < etags[k].size(); ++e) {
            std::array<std::int32_t, 4> quad{};
            bool hex_nodes_only = true;
            for (int a = 0; a < 4; ++a) {
              const auto nit = node_id.find(enodes[k][4 * e + a]);
              hex_nodes_only = hex_nodes_only && nit != node_id.end();
              quad[a] = nit != node_id.end() ? nit->second : -1;
            }
            auto key = quad;
            std::sort(key.begin(), key.end());
            const auto it = hex_nodes_only ? faces.find(key) : faces.end();
            if (it == faces.end()) {
              throw Error(group + ": quadrangle " + std::to_string(etags[k][e]) +
                              " is not a face of any hexahedron",
                          where,
                          "the surface mesh must conform to the hexahedra (mesh it as a boundary "
                          "of the extruded volume), or remove it from the physical group");
            }
            const auto& cands = it->second;
            const FaceCandidate* pick = &cands.front();
            for (const auto& cand : cands) {
              if (same_orientation(cand.cycle, quad)) pick = &cand;
            }
            fset.push_back(pick->ref);
          }
        }
      }
    }
    // Dimensions 0-2: node set from all nodes of the group's elements.
    std::vector<std::size_t> ntags;
    std::vector<double> ncoords;
    gmsh::model::mesh::getNodesForPhysicalGroup(dim, tag, ntags, ncoords);
    auto& nodes = mesh.node_sets[name];
    for (std::size_t t : ntags) {
      const auto it = node_id.find(t);
      if (it == node_id.end()) {
        throw Error(group + " has node " + std::to_string(t) +
                        " (gmsh tag), which belongs to no hexahedron",
                    where,
                    "put only boundaries of the hexahedral volume into physical groups, or "
                    "remove the group");
      }
      nodes.push_back(it->second);
    }
  }
  for (auto& [name, ids] : mesh.node_sets) sort_unique(ids);
  for (auto& [name, ids] : mesh.cell_sets) sort_unique(ids);
  for (auto& [name, fs] : mesh.face_sets) {
    std::sort(fs.begin(), fs.end(), [](const FaceRef& l, const FaceRef& r) {
      return l.cell != r.cell ? l.cell < r.cell : l.face < r.face;
    });
    fs.erase(std::unique(fs.begin(), fs.end()), fs.end());
  }
  return mesh;
}

}  // namespace

VolumeMesh read_gmsh(const std::string& path) {
  const ErrorContext where = in_file(path);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw Error("mesh file not found", where, "check the path and the file name");
  }
  VolumeMesh mesh;
  {
    const std::lock_guard<std::mutex> lock(detail::gmsh_mutex());
    const detail::GmshSession session;
    detail::open_in_gmsh(path, where,
                         "give a gmsh mesh file (.msh, format 2.2 or 4), e.g. written by "
                         "'gmsh -3 model.geo -o model.msh'");
    try {
      mesh = read_open_model(path);
    } catch (const std::string& msg) {
      throw Error("gmsh failed while reading the mesh: " + msg, where,
                  "check the file with 'gmsh " + path + "'");
    }
  }
  check_mesh(mesh, path);
  return mesh;
}

}  // namespace valvesim::mesh
