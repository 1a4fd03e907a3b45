// check_mesh and min_scaled_jacobian.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "common/mesh/checks.hpp"
#include "common/mesh/generators.hpp"
#include "common/mesh/hex_geometry.hpp"
#include "mesh_test_util.hpp"

namespace valvesim::mesh {
namespace {

using test::error_message;

VolumeMesh plate() { return make_plate({.Lx = 1.0, .Ly = 1.0, .nx = 3, .ny = 2}); }

void expect_contains(const std::string& msg, const std::string& part) {
  EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' not in: " << msg;
}

TEST(CheckMesh, AcceptsGeneratedMeshes) {
  EXPECT_NO_THROW(check_mesh(plate(), "plate"));
  EXPECT_NO_THROW(check_mesh(make_hemisphere({}), "hemisphere"));
}

TEST(CheckMesh, InvertedHexNamesCellFileAndFix) {
  VolumeMesh mesh = plate();
  auto& hex = mesh.hexes[4];
  for (int a = 0; a < 4; ++a) std::swap(hex[a], hex[a + 4]);  // mirrored element
  EXPECT_LT(hex_volume(cell_coordinates(mesh, 4)), 0.0);
  const std::string msg = error_message([&] { check_mesh(mesh, "leaflets.vtu"); });
  expect_contains(msg, "leaflets.vtu");
  expect_contains(msg, "cell 4 ");
  expect_contains(msg, "Jacobian");
  expect_contains(msg, "node ordering");
  expect_contains(msg, "swapping nodes 0-3 with 4-7");
  EXPECT_LE(min_scaled_jacobian(mesh), -0.99);
}

TEST(CheckMesh, PartlyInvertedCornerIsFound) {
  VolumeMesh mesh = plate();
  // Push node 6 of cell 0 below its bottom face: a negative Jacobian at one corner only.
  const auto n = mesh.hexes[0][6];
  mesh.points(2, n) = -0.2;
  const std::string msg = error_message([&] { check_mesh(mesh, "m.msh"); });
  expect_contains(msg, "m.msh");
  expect_contains(msg, "cell 0 ");
}

TEST(CheckMesh, ConnectivityErrors) {
  VolumeMesh mesh = plate();
  mesh.hexes[2][3] = 999;
  std::string msg = error_message([&] { check_mesh(mesh, "a.vtu"); });
  expect_contains(msg, "cell 2 refers to node 999");

  mesh = plate();
  mesh.hexes[1][5] = mesh.hexes[1][0];
  msg = error_message([&] { check_mesh(mesh, "a.vtu"); });
  expect_contains(msg, "cell 1 is degenerate");

  mesh = plate();
  mesh.points.conservativeResize(3, mesh.points.cols() + 1);
  mesh.points.col(mesh.points.cols() - 1).setZero();
  msg = error_message([&] { check_mesh(mesh, "a.vtu"); });
  expect_contains(msg, "node " + std::to_string(mesh.points.cols() - 1) + " is used by no cell");

  mesh = plate();
  mesh.points(1, 3) = std::nan("");
  msg = error_message([&] { check_mesh(mesh, "a.vtu"); });
  expect_contains(msg, "node 3 has a non-finite coordinate");

  EXPECT_NE(error_message([] { check_mesh(VolumeMesh{}, "empty.vtu"); }).find("no cells"),
            std::string::npos);
}

TEST(CheckMesh, SetAndFibreErrors) {
  VolumeMesh mesh = plate();
  mesh.node_sets["clamp"] = {0, 1, 1000};
  std::string msg = error_message([&] { check_mesh(mesh, "a.msh"); });
  expect_contains(msg, "node set 'clamp'");
  expect_contains(msg, "1000");

  mesh = plate();
  mesh.node_sets["clamp"] = {3, 1};
  expect_contains(error_message([&] { check_mesh(mesh, "a.msh"); }), "not sorted");

  mesh = plate();
  mesh.cell_sets["belly"] = {6};
  expect_contains(error_message([&] { check_mesh(mesh, "a.msh"); }), "cell set 'belly'");

  mesh = plate();
  mesh.face_sets["load"] = {{0, 6}};
  expect_contains(error_message([&] { check_mesh(mesh, "a.msh"); }), "face set 'load'");

  mesh = plate();
  mesh.fibres.assign(2, Eigen::Vector3d::UnitX());
  expect_contains(error_message([&] { check_mesh(mesh, "a.msh"); }), "2 fibre vectors for 6");

  mesh = plate();
  add_fibres_constant(mesh, Eigen::Vector3d::UnitY());
  EXPECT_NO_THROW(check_mesh(mesh, "a.msh"));
  mesh.fibres[5] *= 2.0;
  msg = error_message([&] { check_mesh(mesh, "a.msh"); });
  expect_contains(msg, "fibre of cell 5");
  expect_contains(msg, "normalise");
}

TEST(MinScaledJacobian, BoxDistortedAndEmpty) {
  EXPECT_NEAR(min_scaled_jacobian(plate()), 1.0, 1e-12);
  VolumeMesh mesh = plate();
  mesh.points(0, mesh.hexes[0][2]) += 0.2;  // skew one corner in-plane
  const double q = min_scaled_jacobian(mesh);
  EXPECT_GT(q, 0.0);
  EXPECT_LT(q, 0.99);
  EXPECT_TRUE(std::isnan(min_scaled_jacobian(VolumeMesh{})));
}

TEST(HexGeometry, VolumeIsExactForAWarpedHex) {
  // Unit cube with one top corner lifted by 0.3: the volume is the integral of the
  // bilinear top height, 1 + 0.3 / 4; also checked by the divergence theorem.
  VolumeMesh mesh = make_plate({.Lx = 1, .Ly = 1, .thickness = 1});
  mesh.points(2, mesh.hexes[0][6]) += 0.3;
  double flux = 0.0;  // (1/3) sum over faces of x . n dA (exact for bilinear faces)
  for (std::int8_t f = 0; f < 6; ++f) {
    const auto nodes = face_nodes(mesh, {0, f});
    // Integrate x . dA with 2x2 Gauss points on the bilinear face.
    const double g = 1.0 / std::sqrt(3.0);
    for (double s : {-g, g}) {
      for (double t : {-g, g}) {
        const double w[4] = {(1 - s) * (1 - t) / 4, (1 + s) * (1 - t) / 4, (1 + s) * (1 + t) / 4,
                             (1 - s) * (1 + t) / 4};
        Eigen::Vector3d x = Eigen::Vector3d::Zero(), xs = x, xt = x;
        const double ds[4] = {-(1 - t) / 4, (1 - t) / 4, (1 + t) / 4, -(1 + t) / 4};
        const double dt[4] = {-(1 - s) / 4, -(1 + s) / 4, (1 + s) / 4, (1 - s) / 4};
        for (int a = 0; a < 4; ++a) {
          x += w[a] * mesh.points.col(nodes[a]);
          xs += ds[a] * mesh.points.col(nodes[a]);
          xt += dt[a] * mesh.points.col(nodes[a]);
        }
        flux += x.dot(xs.cross(xt)) / 3.0;
      }
    }
  }
  EXPECT_NEAR(mesh_volume(mesh), flux, 1e-14);
  EXPECT_NEAR(mesh_volume(mesh), 1.0 + 0.3 / 4.0, 1e-14);
}

}  // namespace
}  // namespace valvesim::mesh
