// write_mesh: VolumeMesh -> .vtu (through valvesim_io) and .msh (through the gmsh API).
#include "common/mesh/write_mesh.hpp"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "common/core/error.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/unstructured_grid.hpp"
#include "common/io/vtu_writer.hpp"
#include "common/mesh/gmsh_session.hpp"

namespace valvesim::mesh {

void write_vtu_mesh(const std::string& path, const VolumeMesh& mesh) {
  io::UnstructuredGrid g;
  g.points = mesh.points;
  for (const auto& h : mesh.hexes) {
    g.add_cell(io::vtk_cell::kHexahedron, std::vector<std::int64_t>(h.begin(), h.end()));
  }
  for (const auto& [name, nodes] : mesh.node_sets) {
    std::vector<double> flag(mesh.num_nodes(), 0.0);
    for (auto n : nodes) flag[static_cast<std::size_t>(n)] = 1.0;
    g.add_point_data("set:" + name, 1, std::move(flag));
  }
  for (const auto& [name, cells] : mesh.cell_sets) {
    std::vector<double> flag(mesh.num_cells(), 0.0);
    for (auto c : cells) flag[static_cast<std::size_t>(c)] = 1.0;
    g.add_cell_data("set:" + name, 1, std::move(flag));
  }
  if (!mesh.fibres.empty()) {
    std::vector<double> f;
    f.reserve(3 * mesh.fibres.size());
    for (const auto& d : mesh.fibres) f.insert(f.end(), {d.x(), d.y(), d.z()});
    g.add_cell_data("fibre", 3, std::move(f));
  }
  io::write_vtu(path, g);
}

namespace {

constexpr int kGmshHex8 = 5;
constexpr int kGmshQuad4 = 3;
constexpr int kGmshPoint = 15;

void write_open_model(const std::string& path, const VolumeMesh& mesh) {
  gmsh::model::add("valvesim");
  // Cells grouped by the cell sets they belong to.
  std::vector<std::string> names;
  for (const auto& [name, cells] : mesh.cell_sets) names.push_back(name);
  std::vector<std::vector<char>> member(names.size(), std::vector<char>(mesh.num_cells(), 0));
  for (std::size_t s = 0; s < names.size(); ++s) {
    for (auto c : mesh.cell_sets.at(names[s])) member[s][static_cast<std::size_t>(c)] = 1;
  }
  std::map<std::vector<char>, std::vector<std::size_t>> groups;  // signature -> cells
  std::vector<std::vector<char>> order;                          // first-seen order
  for (std::size_t c = 0; c < mesh.num_cells(); ++c) {
    std::vector<char> sig(names.size());
    for (std::size_t s = 0; s < names.size(); ++s) sig[s] = member[s][c];
    auto [it, fresh] = groups.try_emplace(sig);
    if (fresh) order.push_back(sig);
    it->second.push_back(c);
  }
  std::vector<std::size_t> node_tags(mesh.num_nodes());
  std::vector<double> coords(3 * mesh.num_nodes());
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    node_tags[n] = n + 1;
    for (int k = 0; k < 3; ++k) coords[3 * n + k] = mesh.points(k, static_cast<Eigen::Index>(n));
  }
  std::vector<std::vector<int>> set_volumes(names.size());
  std::size_t element_tag = 1;
  bool nodes_added = false;
  for (const auto& sig : order) {
    const int volume = gmsh::model::addDiscreteEntity(3);
    if (!nodes_added) {
      gmsh::model::mesh::addNodes(3, volume, node_tags, coords);
      nodes_added = true;
    }
    const auto& cells = groups.at(sig);
    std::vector<std::size_t> tags, nodes;
    for (auto c : cells) {
      tags.push_back(element_tag++);
      for (auto n : mesh.hexes[c]) nodes.push_back(static_cast<std::size_t>(n) + 1);
    }
    gmsh::model::mesh::addElementsByType(volume, kGmshHex8, tags, nodes);
    for (std::size_t s = 0; s < names.size(); ++s) {
      if (sig[s]) set_volumes[s].push_back(volume);
    }
  }
  for (std::size_t s = 0; s < names.size(); ++s) {
    const int g = gmsh::model::addPhysicalGroup(3, set_volumes[s]);
    gmsh::model::setPhysicalName(3, g, names[s]);
  }
  if (names.empty()) {
    // Without any physical volume gmsh would still save the hexahedra (no groups at all),
    // but face and node groups below would hide them: name the whole mesh.
    std::vector<int> all;
    for (std::size_t v = 1; v <= order.size(); ++v) all.push_back(static_cast<int>(v));
    const int g = gmsh::model::addPhysicalGroup(3, all);
    gmsh::model::setPhysicalName(3, g, "all");
  }
  for (const auto& [name, faces] : mesh.face_sets) {
    const int surface = gmsh::model::addDiscreteEntity(2);
    std::vector<std::size_t> tags, nodes;
    for (const FaceRef& f : faces) {
      tags.push_back(element_tag++);
      const auto& hex = mesh.hexes[static_cast<std::size_t>(f.cell)];
      for (int k : kHexFaceNodes[static_cast<std::size_t>(f.face)]) {
        nodes.push_back(static_cast<std::size_t>(hex[static_cast<std::size_t>(k)]) + 1);
      }
    }
    gmsh::model::mesh::addElementsByType(surface, kGmshQuad4, tags, nodes);
    const int g = gmsh::model::addPhysicalGroup(2, {surface});
    gmsh::model::setPhysicalName(2, g, name);
  }
  for (const auto& [name, set] : mesh.node_sets) {
    // A discrete point entity may hold many 1-node elements (a curve may not, in gmsh 4.8).
    const int curve = gmsh::model::addDiscreteEntity(0);
    std::vector<std::size_t> tags, nodes;
    for (auto n : set) {
      tags.push_back(element_tag++);
      nodes.push_back(static_cast<std::size_t>(n) + 1);
    }
    gmsh::model::mesh::addElementsByType(curve, kGmshPoint, tags, nodes);
    const int g = gmsh::model::addPhysicalGroup(0, {curve});
    gmsh::model::setPhysicalName(0, g, name);
  }
  gmsh::option::setNumber("Mesh.MshFileVersion", 4.1);
  gmsh::option::setNumber("Mesh.Binary", 0);
  gmsh::write(path);
}

}  // namespace

void write_gmsh_mesh(const std::string& path, const VolumeMesh& mesh) {
  io::AtomicFile out(path);
  // gmsh chooses the format by extension: keep ".msh" at the end of the temporary name.
  const std::filesystem::path temp = out.temp_path().string() + ".msh";
  {
    std::lock_guard<std::mutex> lock(detail::gmsh_mutex());
    detail::GmshSession session;
    try {
      write_open_model(temp.string(), mesh);
    } catch (const std::string& msg) {
      std::filesystem::remove(temp);
      throw Error("gmsh cannot write the mesh: " + msg, file_context(path),
                  "check that the folder is writable and the disk has space");
    } catch (const std::exception& e) {
      std::filesystem::remove(temp);
      throw Error(std::string("gmsh cannot write the mesh: ") + e.what(), file_context(path),
                  "check that the folder is writable and the disk has space");
    }
  }
  out.commit_from(temp);
}

}  // namespace valvesim::mesh
