#include "common/mesh/checks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "common/core/error.hpp"
#include "common/mesh/error_context.hpp"
#include "common/mesh/hex_geometry.hpp"

namespace valvesim::mesh {
namespace {

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

void check_id_set(const std::string& kind, const std::string& name,
                  const std::vector<std::int32_t>& ids, std::size_t limit,
                  const std::string& source) {
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] < 0 || static_cast<std::size_t>(ids[i]) >= limit) {
      throw Error(kind + " set '" + name + "' refers to " + kind + " " + std::to_string(ids[i]) +
                      ", outside [0, " + std::to_string(limit) + ")",
                  in_file(source), "remove the entry or fix the set (ids are 0-based)");
    }
    if (i > 0 && ids[i] <= ids[i - 1]) {
      throw Error(kind + " set '" + name + "' is not sorted and unique (entry " +
                      std::to_string(i) + " = " + std::to_string(ids[i]) + ")",
                  in_file(source), "sort the ids and remove duplicates");
    }
  }
}

}  // namespace

void check_mesh(const VolumeMesh& mesh, const std::string& source) {
  const ErrorContext where = in_file(source);
  const std::size_t nn = mesh.num_nodes();
  for (Eigen::Index n = 0; n < mesh.points.cols(); ++n) {
    if (!mesh.points.col(n).allFinite()) {
      throw Error("node " + std::to_string(n) + " has a non-finite coordinate", where,
                  "check the coordinates in the mesh file");
    }
  }
  for (std::size_t c = 0; c < mesh.num_cells(); ++c) {
    const auto& hex = mesh.hexes[c];
    for (int a = 0; a < 8; ++a) {
      if (hex[a] < 0 || static_cast<std::size_t>(hex[a]) >= nn) {
        throw Error("cell " + std::to_string(c) + " refers to node " + std::to_string(hex[a]) +
                        ", outside [0, " + std::to_string(nn) + ")",
                    where, "fix the connectivity (node ids are 0-based)");
      }
      for (int b = 0; b < a; ++b) {
        if (hex[a] == hex[b]) {
          throw Error("cell " + std::to_string(c) + " is degenerate: node " +
                          std::to_string(hex[a]) + " appears twice (local nodes " +
                          std::to_string(b) + " and " + std::to_string(a) + ")",
                      where,
                      "use 8 distinct nodes per hexahedron; collapsed hexahedra (prisms, "
                      "pyramids) are not supported by the solid-shell element");
        }
      }
    }
  }
  if (mesh.num_cells() == 0) {
    throw Error("the mesh has no cells", where, "give a mesh with at least one hexahedron");
  }
  std::vector<char> used(nn, 0);
  for (const auto& hex : mesh.hexes)
    for (std::int32_t n : hex) used[static_cast<std::size_t>(n)] = 1;
  if (const auto it = std::find(used.begin(), used.end(), 0); it != used.end()) {
    throw Error("node " + std::to_string(it - used.begin()) + " is used by no cell", where,
                "remove unused points (a free node has no stiffness and makes the solid "
                "problem singular)");
  }
  for (std::size_t c = 0; c < mesh.num_cells(); ++c) {
    const HexCoords x = cell_coordinates(mesh, c);
    const auto det = hex_corner_jacobians(x);
    const int worst = static_cast<int>(std::min_element(det.begin(), det.end()) - det.begin());
    if (!(det[worst] > 0.0)) {
      const double vol = hex_volume(x);
      throw Error(
          "cell " + std::to_string(c) + " is inverted or degenerate: Jacobian determinant " +
              num(det[worst]) + " at its local corner " + std::to_string(worst) + " (node " +
              std::to_string(mesh.hexes[c][worst]) + "), cell volume " + num(vol),
          where,
          vol < 0.0 ? "check the node ordering: valvesim expects VTK_HEXAHEDRON order (nodes 0-3 "
                      "counter-clockwise around the bottom face seen from the top, nodes 4-7 above "
                      "them); a mirrored element must be reversed by swapping nodes 0-3 with 4-7"
                    : "check the node ordering (VTK_HEXAHEDRON: nodes 0-3 counter-clockwise around "
                      "the bottom face seen from the top, 4-7 above them) and remove collapsed or "
                      "badly distorted elements");
    }
  }
  for (const auto& [name, ids] : mesh.node_sets) check_id_set("node", name, ids, nn, source);
  for (const auto& [name, ids] : mesh.cell_sets) {
    check_id_set("cell", name, ids, mesh.num_cells(), source);
  }
  for (const auto& [name, faces] : mesh.face_sets) {
    for (const FaceRef& f : faces) {
      if (f.cell < 0 || static_cast<std::size_t>(f.cell) >= mesh.num_cells() || f.face < 0 ||
          f.face > 5) {
        throw Error("face set '" + name + "' refers to face " + std::to_string(f.face) +
                        " of cell " + std::to_string(f.cell) + ", which does not exist (" +
                        std::to_string(mesh.num_cells()) + " cells, faces 0-5)",
                    where, "fix the face set");
      }
    }
  }
  if (!mesh.fibres.empty()) {
    if (mesh.fibres.size() != mesh.num_cells()) {
      throw Error("the mesh has " + std::to_string(mesh.fibres.size()) + " fibre vectors for " +
                      std::to_string(mesh.num_cells()) + " cells",
                  where, "give exactly one fibre direction per cell, or none");
    }
    for (std::size_t c = 0; c < mesh.fibres.size(); ++c) {
      const double len = mesh.fibres[c].norm();
      if (!std::isfinite(len) || std::abs(len - 1.0) > 1e-5) {
        throw Error(
            "the fibre of cell " + std::to_string(c) + " has length " + num(len) + ", not 1", where,
            "normalise the fibre directions to unit length");
      }
    }
  }
}

double cell_scaled_jacobian(const VolumeMesh& mesh, std::size_t cell) {
  const HexCoords x = cell_coordinates(mesh, cell);
  double worst = std::numeric_limits<double>::infinity();
  for (const auto& corner : kHexCorners) {
    const Eigen::Matrix3d jac = hex_jacobian(x, corner[0], corner[1], corner[2]);
    const double scale = jac.col(0).norm() * jac.col(1).norm() * jac.col(2).norm();
    worst = std::min(worst, scale > 0.0 ? jac.determinant() / scale : 0.0);
  }
  return worst;
}

double min_scaled_jacobian(const VolumeMesh& mesh) {
  double worst = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t c = 0; c < mesh.num_cells(); ++c) {
    const double q = cell_scaled_jacobian(mesh, c);
    if (std::isnan(worst) || q < worst) worst = q;
  }
  return worst;
}

}  // namespace valvesim::mesh
