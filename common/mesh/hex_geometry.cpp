#include "common/mesh/hex_geometry.hpp"

#include <Eigen/Geometry>
#include <cassert>
#include <cmath>

namespace valvesim::mesh {

HexCoords cell_coordinates(const VolumeMesh& mesh, std::size_t cell) {
  assert(cell < mesh.num_cells());
  HexCoords x;
  for (int a = 0; a < 8; ++a) x.col(a) = mesh.points.col(mesh.hexes[cell][a]);
  return x;
}

Eigen::Matrix3d hex_jacobian(const HexCoords& x, double xi, double eta, double zeta) {
  Eigen::Matrix3d jac = Eigen::Matrix3d::Zero();
  for (int a = 0; a < 8; ++a) {
    const double xa = kHexCorners[a][0];
    const double ya = kHexCorners[a][1];
    const double za = kHexCorners[a][2];
    const double dxi = 0.125 * xa * (1 + ya * eta) * (1 + za * zeta);
    const double deta = 0.125 * ya * (1 + xa * xi) * (1 + za * zeta);
    const double dzeta = 0.125 * za * (1 + xa * xi) * (1 + ya * eta);
    jac.col(0) += dxi * x.col(a);
    jac.col(1) += deta * x.col(a);
    jac.col(2) += dzeta * x.col(a);
  }
  return jac;
}

std::array<double, 8> hex_corner_jacobians(const HexCoords& x) {
  std::array<double, 8> det{};
  for (int a = 0; a < 8; ++a) {
    det[a] = hex_jacobian(x, kHexCorners[a][0], kHexCorners[a][1], kHexCorners[a][2]).determinant();
  }
  return det;
}

double hex_volume(const HexCoords& x) {
  const double g = 1.0 / std::sqrt(3.0);
  double vol = 0.0;
  for (int a = 0; a < 8; ++a) {
    vol += hex_jacobian(x, g * kHexCorners[a][0], g * kHexCorners[a][1], g * kHexCorners[a][2])
               .determinant();
  }
  return vol;
}

Eigen::Vector3d hex_centroid(const HexCoords& x) { return x.rowwise().mean(); }

Eigen::Vector3d hex_midsurface_normal(const HexCoords& x) {
  const Eigen::Matrix3d jac = hex_jacobian(x, 0.0, 0.0, 0.0);
  const Eigen::Vector3d n = jac.col(0).cross(jac.col(1));
  const double len = n.norm();
  if (!(len > 0.0)) return Eigen::Vector3d::Zero();
  return n / len;
}

double mesh_volume(const VolumeMesh& mesh) {
  double vol = 0.0;
  for (std::size_t c = 0; c < mesh.num_cells(); ++c) vol += hex_volume(cell_coordinates(mesh, c));
  return vol;
}

std::array<std::int32_t, 4> face_nodes(const VolumeMesh& mesh, FaceRef face) {
  assert(face.cell >= 0 && static_cast<std::size_t>(face.cell) < mesh.num_cells());
  assert(face.face >= 0 && face.face < 6);
  const auto& hex = mesh.hexes[static_cast<std::size_t>(face.cell)];
  const auto& local = kHexFaceNodes[static_cast<std::size_t>(face.face)];
  return {hex[local[0]], hex[local[1]], hex[local[2]], hex[local[3]]};
}

Eigen::Vector3d face_area_vector(const VolumeMesh& mesh, FaceRef face) {
  const auto n = face_nodes(mesh, face);
  const Eigen::Vector3d d1 = mesh.points.col(n[2]) - mesh.points.col(n[0]);
  const Eigen::Vector3d d2 = mesh.points.col(n[3]) - mesh.points.col(n[1]);
  return 0.5 * d1.cross(d2);
}

}  // namespace valvesim::mesh
