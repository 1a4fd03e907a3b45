#pragma once
// Geometry of trilinear hexahedra in VTK_HEXAHEDRON order (see volume_mesh.hpp):
// shape-function derivatives, Jacobians, volumes, centroids, mid-surface normals
// and face area vectors. Header-light: only Eigen and VolumeMesh.
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products of the returned vectors
#include <Eigen/LU>        // determinants of the returned Jacobians
#include <array>
#include <cstdint>

#include "common/mesh/volume_mesh.hpp"

namespace valvesim::mesh {

/// Natural coordinates (xi, eta, zeta) of the 8 corners, in VTK_HEXAHEDRON order.
inline constexpr std::array<std::array<double, 3>, 8> kHexCorners = {{{-1, -1, -1},
                                                                      {+1, -1, -1},
                                                                      {+1, +1, -1},
                                                                      {-1, +1, -1},
                                                                      {-1, -1, +1},
                                                                      {+1, -1, +1},
                                                                      {+1, +1, +1},
                                                                      {-1, +1, +1}}};

/// Nodal coordinates of one hexahedron, one column per local node.
using HexCoords = Eigen::Matrix<double, 3, 8>;

/// Coordinates of the 8 nodes of `cell` (no range check beyond assert()).
HexCoords cell_coordinates(const VolumeMesh& mesh, std::size_t cell);

/// Jacobian of the trilinear map at natural coordinates (xi, eta, zeta):
/// columns are dx/dxi, dx/deta, dx/dzeta.
Eigen::Matrix3d hex_jacobian(const HexCoords& x, double xi, double eta, double zeta);

/// Jacobian determinants at the 8 corners, in local node order.
std::array<double, 8> hex_corner_jacobians(const HexCoords& x);

/// Volume of a trilinear hexahedron (2x2x2 Gauss quadrature of det J, which is exact).
/// Negative for an inverted element.
double hex_volume(const HexCoords& x);

/// Average of the 8 nodes (the image of xi = eta = zeta = 0).
Eigen::Vector3d hex_centroid(const HexCoords& x);

/// Unit normal of the mid-surface zeta = 0 at its centre, i.e. normalised
/// dx/dxi x dx/deta at (0, 0, 0); for generator meshes this is the surface normal
/// (the direction of zeta). Returns the zero vector for a degenerate element.
Eigen::Vector3d hex_midsurface_normal(const HexCoords& x);

/// Sum of the cell volumes.
double mesh_volume(const VolumeMesh& mesh);

/// Global node ids of a face, in the kHexFaceNodes order (outward-normal cycle).
std::array<std::int32_t, 4> face_nodes(const VolumeMesh& mesh, FaceRef face);

/// Vector area of a (bilinear) face: outward normal times area, exact for warped faces.
Eigen::Vector3d face_area_vector(const VolumeMesh& mesh, FaceRef face);

}  // namespace valvesim::mesh
