#pragma once
// Geometric selection of nodes and boundary faces, for boundary conditions and
// loads. Tolerances are absolute distances in the mesh's length unit. Node lists
// come back sorted and unique; face lists sorted by (cell, face).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "common/mesh/volume_mesh.hpp"

namespace valvesim::mesh {

/// Faces that belong to exactly one hexahedron (matched by their 4 node ids).
std::vector<FaceRef> boundary_faces(const VolumeMesh& mesh);

/// Nodes with lo - tol <= x <= hi + tol in every component.
std::vector<std::int32_t> nodes_in_box(const VolumeMesh& mesh, const Eigen::Vector3d& lo,
                                       const Eigen::Vector3d& hi, double tol = 1e-9);

/// Nodes within tol of the plane through `point` with normal `normal` (any length > 0).
std::vector<std::int32_t> nodes_on_plane(const VolumeMesh& mesh, const Eigen::Vector3d& point,
                                         const Eigen::Vector3d& normal, double tol = 1e-9);

/// Nodes whose distance to the axis (axis_point, axis_dir) is within tol of radius.
std::vector<std::int32_t> nodes_on_cylinder(const VolumeMesh& mesh,
                                            const Eigen::Vector3d& axis_point,
                                            const Eigen::Vector3d& axis_dir, double radius,
                                            double tol = 1e-9);

/// Boundary faces whose 4 nodes all lie in the box (see nodes_in_box).
std::vector<FaceRef> boundary_faces_in_box(const VolumeMesh& mesh, const Eigen::Vector3d& lo,
                                           const Eigen::Vector3d& hi, double tol = 1e-9);

/// Boundary faces whose 4 nodes all lie on the plane (see nodes_on_plane).
std::vector<FaceRef> boundary_faces_on_plane(const VolumeMesh& mesh, const Eigen::Vector3d& point,
                                             const Eigen::Vector3d& normal, double tol = 1e-9);

/// Sorted, unique node ids of the faces.
std::vector<std::int32_t> nodes_of_faces(const VolumeMesh& mesh, const std::vector<FaceRef>& faces);

}  // namespace valvesim::mesh
