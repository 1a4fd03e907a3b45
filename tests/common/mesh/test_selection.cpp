// Geometric selection of nodes and boundary faces.
#include <gtest/gtest.h>

#include "common/mesh/generators.hpp"
#include "common/mesh/hex_geometry.hpp"
#include "common/mesh/selection.hpp"
#include "mesh_test_util.hpp"

namespace valvesim::mesh {
namespace {

using test::as_set;
using test::error_message;

VolumeMesh plate() {
  return make_plate({.Lx = 2.0, .Ly = 1.0, .thickness = 0.1, .nx = 4, .ny = 3, .nz = 1});
}

TEST(BoundaryFaces, PlateHasItsSixSides) {
  const VolumeMesh mesh = plate();
  const auto faces = boundary_faces(mesh);
  // 12 top + 12 bottom + 2 x 3 (x sides) + 2 x 4 (y sides).
  EXPECT_EQ(faces.size(), 38u);
  EXPECT_TRUE(std::is_sorted(faces.begin(), faces.end(), [](const FaceRef& l, const FaceRef& r) {
    return l.cell != r.cell ? l.cell < r.cell : l.face < r.face;
  }));
  // Outward normals of a closed surface sum to zero; areas add up.
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double area = 0.0;
  for (const FaceRef& f : faces) {
    sum += face_area_vector(mesh, f);
    area += face_area_vector(mesh, f).norm();
  }
  EXPECT_LT(sum.norm(), 1e-14);
  EXPECT_NEAR(area, 2 * 2.0 * 1.0 + 2 * 0.1 * (2.0 + 1.0), 1e-13);
  // A two-layer plate has no faces between the layers on the boundary.
  const VolumeMesh thick = make_plate({.nx = 2, .ny = 2, .nz = 2});
  EXPECT_EQ(boundary_faces(thick).size(), 4u + 4u + 4u * 4u);
}

TEST(NodeSelection, BoxPlaneCylinderMatchTheGeneratorSets) {
  const VolumeMesh mesh = plate();
  EXPECT_EQ(nodes_in_box(mesh, Eigen::Vector3d(0, -1, -1), Eigen::Vector3d(0, 2, 1), 1e-9),
            mesh.node_sets.at("xmin"));
  EXPECT_EQ(nodes_on_plane(mesh, Eigen::Vector3d(2, 0, 0), Eigen::Vector3d(-5, 0, 0), 1e-9),
            mesh.node_sets.at("xmax"));
  EXPECT_EQ(nodes_on_plane(mesh, Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d::UnitZ()),
            mesh.node_sets.at("top"));
  // A small box around one corner picks its 2 nodes (bottom and top).
  EXPECT_EQ(nodes_in_box(mesh, Eigen::Vector3d(1.9, 0.9, -1), Eigen::Vector3d(3, 3, 1)).size(), 2u);
  EXPECT_TRUE(nodes_in_box(mesh, Eigen::Vector3d(5, 5, 5), Eigen::Vector3d(6, 6, 6)).empty());

  const VolumeMesh cyl = make_cylinder_segment(
      {.radius = 1.0, .length = 1.0, .thickness = 0.1, .ncirc = 8, .naxial = 2});
  EXPECT_EQ(nodes_on_cylinder(cyl, Eigen::Vector3d(0, 0, -3), Eigen::Vector3d(0, 0, 7), 1.05, 1e-9),
            cyl.node_sets.at("outer"));
  EXPECT_EQ(nodes_on_cylinder(cyl, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0.95),
            cyl.node_sets.at("inner"));
}

TEST(FaceSelection, BoxAndPlaneMatchTheGeneratorSets) {
  const VolumeMesh mesh = plate();
  EXPECT_EQ(
      as_set(boundary_faces_on_plane(mesh, Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0, 0, 2))),
      as_set(mesh.face_sets.at("top")));
  EXPECT_EQ(
      as_set(boundary_faces_on_plane(mesh, Eigen::Vector3d(0, 1, 0), Eigen::Vector3d::UnitY())),
      as_set(mesh.face_sets.at("ymax")));
  // Box around x <= 0.5: the bottom and top faces of the first column and the xmin side.
  const auto faces =
      boundary_faces_in_box(mesh, Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(0.5, 2, 1));
  EXPECT_EQ(faces.size(), 3u + 3u + 3u + 1u + 1u);
  for (auto n : nodes_of_faces(mesh, faces)) EXPECT_LE(mesh.points(0, n), 0.5);
  EXPECT_EQ(nodes_of_faces(mesh, mesh.face_sets.at("xmax")), mesh.node_sets.at("xmax"));
  EXPECT_TRUE(nodes_of_faces(mesh, {}).empty());
}

TEST(NodeSelection, ZeroDirectionIsAnError) {
  const VolumeMesh mesh = plate();
  std::string msg = error_message(
      [&] { nodes_on_plane(mesh, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()); });
  EXPECT_NE(msg.find("normal"), std::string::npos) << msg;
  msg = error_message(
      [&] { nodes_on_cylinder(mesh, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 1.0); });
  EXPECT_NE(msg.find("axis_dir"), std::string::npos) << msg;
}

}  // namespace
}  // namespace valvesim::mesh
