// Generators: counts, exact and converging volumes, positive Jacobians, sets,
// seams, and the orientation of zeta / the top faces along the surface normal.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <numbers>

#include "common/mesh/checks.hpp"
#include "common/mesh/generators.hpp"
#include "common/mesh/hex_geometry.hpp"
#include "common/mesh/selection.hpp"
#include "mesh_test_util.hpp"

namespace valvesim::mesh {
namespace {

using test::as_set;
using test::error_message;
constexpr double kPi = std::numbers::pi;
using NormalField = std::function<Eigen::Vector3d(const Eigen::Vector3d&)>;

/// Checks shared by every generator: valid mesh, positive corner Jacobians, face
/// sets disjoint and covering the boundary, node set = nodes of the same-named
/// face set (or, for face set `alias.first`, of node set `alias.second`), cell set "all".
void expect_consistent(const VolumeMesh& mesh,
                       const std::pair<std::string, std::string>& alias = {}) {
  EXPECT_NO_THROW(check_mesh(mesh, "generator"));
  int non_positive = 0;
  for (std::size_t c = 0; c < mesh.num_cells(); ++c) {
    for (double det : hex_corner_jacobians(cell_coordinates(mesh, c))) non_positive += det <= 0;
  }
  EXPECT_EQ(non_positive, 0);
  std::size_t total = 0;
  std::set<std::tuple<int, int>> covered;
  for (const auto& [name, faces] : mesh.face_sets) {
    total += faces.size();
    const auto s = as_set(faces);
    covered.insert(s.begin(), s.end());
    const std::string node_set = name == alias.first ? alias.second : name;
    ASSERT_TRUE(mesh.node_sets.count(node_set)) << node_set;
    EXPECT_EQ(mesh.node_sets.at(node_set), nodes_of_faces(mesh, faces)) << name;
  }
  EXPECT_EQ(total, covered.size()) << "face sets overlap";
  EXPECT_EQ(covered, as_set(boundary_faces(mesh)));
  ASSERT_TRUE(mesh.cell_sets.count("all"));
  EXPECT_EQ(mesh.cell_sets.at("all").size(), mesh.num_cells());
  EXPECT_EQ(mesh.cell_sets.at("all").back(), static_cast<int>(mesh.num_cells()) - 1);
}

/// Top faces point along the surface normal, bottom faces against it, and each
/// cell's zeta (mid-surface normal) along it.
void expect_oriented(const VolumeMesh& mesh, const std::string& bottom, const std::string& top,
                     const NormalField& normal) {
  for (const FaceRef& f : mesh.face_sets.at(top)) {
    const auto nodes = face_nodes(mesh, f);
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (auto n : nodes) c += 0.25 * mesh.points.col(n);
    EXPECT_GT(face_area_vector(mesh, f).normalized().dot(normal(c)), 0.99);
  }
  for (const FaceRef& f : mesh.face_sets.at(bottom)) {
    const auto nodes = face_nodes(mesh, f);
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (auto n : nodes) c += 0.25 * mesh.points.col(n);
    EXPECT_LT(face_area_vector(mesh, f).normalized().dot(normal(c)), -0.99);
  }
  for (std::size_t c = 0; c < mesh.num_cells(); ++c) {
    const HexCoords x = cell_coordinates(mesh, c);
    EXPECT_GT(hex_midsurface_normal(x).dot(normal(hex_centroid(x))), 0.99);
    // zeta runs from node a (bottom) to node a + 4 (top) along the normal.
    EXPECT_GT((x.col(4) - x.col(0)).dot(normal(hex_centroid(x))), 0.0);
  }
}

double distance_to_z_axis(const Eigen::Vector3d& x) { return std::hypot(x.x(), x.y()); }

// ---------------------------------------------------------------- plate

TEST(MakePlate, CountsVolumeSetsAndOrientation) {
  const PlateSpec spec{.Lx = 2.0,
                       .Ly = 0.5,
                       .thickness = 0.1,
                       .nx = 4,
                       .ny = 3,
                       .nz = 1,
                       .origin = Eigen::Vector3d(1.0, -1.0, 0.5)};
  const VolumeMesh mesh = make_plate(spec);
  EXPECT_EQ(mesh.num_nodes(), 5u * 4u * 2u);
  EXPECT_EQ(mesh.num_cells(), 12u);
  EXPECT_NEAR(mesh_volume(mesh), 2.0 * 0.5 * 0.1, 1e-14);
  EXPECT_NEAR(min_scaled_jacobian(mesh), 1.0, 1e-12);
  expect_consistent(mesh);
  expect_oriented(mesh, "bottom", "top",
                  [](const Eigen::Vector3d&) { return Eigen::Vector3d(Eigen::Vector3d::UnitZ()); });

  EXPECT_EQ(mesh.node_sets.at("xmin").size(), 4u * 2u);
  EXPECT_EQ(mesh.face_sets.at("xmin").size(), 3u);
  EXPECT_EQ(mesh.node_sets.at("ymax").size(), 5u * 2u);
  EXPECT_EQ(mesh.face_sets.at("ymax").size(), 4u);
  EXPECT_EQ(mesh.node_sets.at("top").size(), 20u);
  EXPECT_EQ(mesh.face_sets.at("bottom").size(), 12u);
  for (auto n : mesh.node_sets.at("xmin")) EXPECT_DOUBLE_EQ(mesh.points(0, n), 1.0);
  for (auto n : mesh.node_sets.at("xmax")) EXPECT_DOUBLE_EQ(mesh.points(0, n), 3.0);
  for (auto n : mesh.node_sets.at("ymin")) EXPECT_DOUBLE_EQ(mesh.points(1, n), -1.0);
  for (auto n : mesh.node_sets.at("ymax")) EXPECT_DOUBLE_EQ(mesh.points(1, n), -0.5);
  for (auto n : mesh.node_sets.at("bottom")) EXPECT_DOUBLE_EQ(mesh.points(2, n), 0.45);
  for (auto n : mesh.node_sets.at("top")) EXPECT_DOUBLE_EQ(mesh.points(2, n), 0.55);
  // Mid-surface (zeta = 0) at the origin's z for one element through the thickness.
  for (const auto& hex : mesh.hexes) {
    for (int a = 0; a < 4; ++a) {
      EXPECT_NEAR(0.5 * (mesh.points(2, hex[a]) + mesh.points(2, hex[a + 4])), 0.5, 1e-15);
    }
  }
}

TEST(MakePlate, SeveralLayersThroughTheThickness) {
  const VolumeMesh mesh =
      make_plate({.Lx = 1.0, .Ly = 1.0, .thickness = 0.3, .nx = 2, .ny = 2, .nz = 3});
  EXPECT_EQ(mesh.num_nodes(), 9u * 4u);
  EXPECT_EQ(mesh.num_cells(), 12u);
  EXPECT_NEAR(mesh_volume(mesh), 0.3, 1e-14);
  expect_consistent(mesh);
  EXPECT_EQ(mesh.face_sets.at("top").size(), 4u);
  EXPECT_EQ(mesh.face_sets.at("xmin").size(), 6u);  // 2 along y x 3 layers
  EXPECT_EQ(mesh.node_sets.at("xmin").size(), 12u);
  for (const FaceRef& f : mesh.face_sets.at("top")) {
    EXPECT_EQ(f.face, 1);
    EXPECT_GE(f.cell, 8);  // last layer
  }
}

TEST(MakePlate, RejectsInvalidSpecs) {
  std::string msg = error_message([] { make_plate({.Lx = -1.0}); });
  EXPECT_NE(msg.find("PlateSpec.Lx"), std::string::npos) << msg;
  EXPECT_NE(msg.find("-1"), std::string::npos) << msg;
  msg = error_message([] { make_plate({.nx = 0}); });
  EXPECT_NE(msg.find("PlateSpec.nx"), std::string::npos) << msg;
}

// ---------------------------------------------------------------- annular plate

double annulus_error(int ntheta) {
  const AnnularSpec spec{.r_inner = 6.0,
                         .r_outer = 10.0,
                         .theta0 = 0.0,
                         .theta1 = 2 * kPi,
                         .thickness = 0.03,
                         .nr = 2,
                         .ntheta = ntheta};
  const double exact = kPi * (100.0 - 36.0) * 0.03;
  return std::abs(mesh_volume(make_annular_plate(spec)) - exact) / exact;
}

TEST(MakeAnnularPlate, SectorCountsVolumeAndOrientation) {
  const AnnularSpec spec{.r_inner = 1.0,
                         .r_outer = 2.0,
                         .theta0 = 0.25,
                         .theta1 = 0.25 + kPi / 2,
                         .thickness = 0.05,
                         .nr = 3,
                         .ntheta = 6,
                         .nz = 1};
  const VolumeMesh mesh = make_annular_plate(spec);
  EXPECT_EQ(mesh.num_nodes(), 4u * 7u * 2u);
  EXPECT_EQ(mesh.num_cells(), 18u);
  // Straight-edged cells: the polygonal annulus between the chords is exact.
  const double dtheta = (kPi / 2) / 6;
  EXPECT_NEAR(mesh_volume(mesh), 6 * 0.5 * std::sin(dtheta) * (4.0 - 1.0) * 0.05, 1e-13);
  expect_consistent(mesh);
  expect_oriented(mesh, "bottom", "top",
                  [](const Eigen::Vector3d&) { return Eigen::Vector3d(Eigen::Vector3d::UnitZ()); });
  EXPECT_EQ(mesh.node_sets.at("inner").size(), 7u * 2u);
  EXPECT_EQ(mesh.face_sets.at("outer").size(), 6u);
  EXPECT_EQ(mesh.face_sets.at("theta1").size(), 3u);
  for (auto n : mesh.node_sets.at("inner")) {
    EXPECT_NEAR(distance_to_z_axis(mesh.points.col(n)), 1.0, 1e-14);
  }
  for (auto n : mesh.node_sets.at("theta1")) {
    EXPECT_NEAR(std::atan2(mesh.points(1, n), mesh.points(0, n)), 0.25 + kPi / 2, 1e-14);
  }
}

TEST(MakeAnnularPlate, VolumeConvergesToTheExactAnnulus) {
  const double e8 = annulus_error(8), e16 = annulus_error(16), e32 = annulus_error(32);
  EXPECT_GT(e8, e16);
  EXPECT_GT(e16, e32);
  EXPECT_NEAR(e8 / e16, 4.0, 0.2);  // second order in the angular spacing
  EXPECT_NEAR(e16 / e32, 4.0, 0.1);
  EXPECT_LT(e32, 7e-3);  // 1 - sin(h) / h with h = 2 pi / 32
}

TEST(MakeAnnularPlate, FullCircleStaysSlitUnlessClosed) {
  AnnularSpec spec{.r_inner = 6.0,
                   .r_outer = 10.0,
                   .theta0 = 0.0,
                   .theta1 = 2 * kPi,
                   .thickness = 0.03,
                   .nr = 2,
                   .ntheta = 12};
  const VolumeMesh slit = make_annular_plate(spec);
  EXPECT_EQ(slit.num_nodes(), 3u * 13u * 2u);
  expect_consistent(slit);
  const auto& t0 = slit.node_sets.at("theta0");
  const auto& t1 = slit.node_sets.at("theta1");
  ASSERT_EQ(t0.size(), 6u);
  ASSERT_EQ(t1.size(), 6u);
  for (std::size_t i = 0; i < t0.size(); ++i) {
    EXPECT_NE(t0[i], t1[i]);  // distinct nodes ...
    EXPECT_LT((slit.points.col(t0[i]) - slit.points.col(t1[i])).norm(), 1e-12);  // ... coincident
  }
  // The slit sides are boundary faces: 2 x nr of them besides top/bottom/inner/outer.
  EXPECT_EQ(boundary_faces(slit).size(), 2u * 24u + 2u * 12u + 2u * 2u);

  spec.closed = true;
  const VolumeMesh closed = make_annular_plate(spec);
  EXPECT_EQ(closed.num_nodes(), 3u * 12u * 2u);
  expect_consistent(closed);
  EXPECT_EQ(closed.node_sets.count("theta0"), 0u);
  EXPECT_EQ(closed.face_sets.count("theta1"), 0u);
  EXPECT_EQ(boundary_faces(closed).size(), 2u * 24u + 2u * 12u);
  EXPECT_NEAR(mesh_volume(closed), mesh_volume(slit), 1e-12);
  for (Eigen::Index a = 0; a < closed.points.cols(); ++a) {
    for (Eigen::Index b = 0; b < a; ++b) {
      ASSERT_GT((closed.points.col(a) - closed.points.col(b)).norm(), 1e-6) << a << " " << b;
    }
  }
}

TEST(MakeAnnularPlate, RejectsClosedSectorAndBadRadii) {
  std::string msg = error_message([] {
    make_annular_plate({.r_inner = 1, .r_outer = 2, .theta0 = 0, .theta1 = 1.0, .closed = true});
  });
  EXPECT_NE(msg.find("AnnularSpec.closed"), std::string::npos) << msg;
  msg = error_message([] { make_annular_plate({.r_inner = 2, .r_outer = 1}); });
  EXPECT_NE(msg.find("AnnularSpec.r_outer"), std::string::npos) << msg;
  msg = error_message([] { make_annular_plate({.ntheta = 2}); });  // full circle, 2 elements
  EXPECT_NE(msg.find("less than pi"), std::string::npos) << msg;
}

// ---------------------------------------------------------------- cylinder

double cylinder_error(int ncirc) {
  const CylinderSpec spec{
      .radius = 1.0, .length = 2.0, .thickness = 0.1, .ncirc = ncirc, .naxial = 2};
  const double exact = kPi * (1.05 * 1.05 - 0.95 * 0.95) * 2.0;
  return std::abs(mesh_volume(make_cylinder_segment(spec)) - exact) / exact;
}

TEST(MakeCylinderSegment, SegmentSetsVolumeAndOutwardZeta) {
  const CylinderSpec spec{.radius = 1.0,
                          .length = 3.0,
                          .theta0 = 0.0,
                          .theta1 = kPi / 2,
                          .thickness = 0.1,
                          .ncirc = 5,
                          .naxial = 4,
                          .nz = 1};
  const VolumeMesh mesh = make_cylinder_segment(spec);
  EXPECT_EQ(mesh.num_nodes(), 6u * 5u * 2u);
  EXPECT_EQ(mesh.num_cells(), 20u);
  const double dtheta = (kPi / 2) / 5;
  EXPECT_NEAR(mesh_volume(mesh), 5 * 0.5 * std::sin(dtheta) * (1.05 * 1.05 - 0.95 * 0.95) * 3.0,
              1e-13);
  expect_consistent(mesh);
  expect_oriented(mesh, "inner", "outer", [](const Eigen::Vector3d& x) {
    return Eigen::Vector3d(Eigen::Vector3d(x.x(), x.y(), 0.0).normalized());
  });
  EXPECT_EQ(mesh.node_sets.at("theta0").size(), 5u * 2u);
  EXPECT_EQ(mesh.face_sets.at("z1").size(), 5u);
  for (auto n : mesh.node_sets.at("z0")) EXPECT_EQ(mesh.points(2, n), 0.0);
  for (auto n : mesh.node_sets.at("z1")) EXPECT_DOUBLE_EQ(mesh.points(2, n), 3.0);
  for (auto n : mesh.node_sets.at("theta0")) EXPECT_EQ(mesh.points(1, n), 0.0);
  for (auto n : mesh.node_sets.at("theta1")) EXPECT_EQ(mesh.points(0, n), 0.0);
  for (auto n : mesh.node_sets.at("inner")) {
    EXPECT_NEAR(distance_to_z_axis(mesh.points.col(n)), 0.95, 1e-14);
  }
  for (auto n : mesh.node_sets.at("outer")) {
    EXPECT_NEAR(distance_to_z_axis(mesh.points.col(n)), 1.05, 1e-14);
  }
}

TEST(MakeCylinderSegment, FullCircleMergesTheSeamAndConverges) {
  const VolumeMesh mesh = make_cylinder_segment({.ncirc = 16, .naxial = 3});
  EXPECT_EQ(mesh.num_nodes(), 16u * 4u * 2u);
  EXPECT_EQ(mesh.num_cells(), 48u);
  EXPECT_EQ(mesh.node_sets.count("theta0"), 0u);
  expect_consistent(mesh);
  const double e8 = cylinder_error(8), e16 = cylinder_error(16), e32 = cylinder_error(32);
  EXPECT_GT(e8, e16);
  EXPECT_GT(e16, e32);
  EXPECT_NEAR(e16 / e32, 4.0, 0.1);
  EXPECT_LT(e32, 1e-2);
}

// ---------------------------------------------------------------- hemisphere

double hemisphere_error(int n) {
  const HemisphereSpec spec{.radius = 10.0,
                            .thickness = 0.04,
                            .hole_angle = kPi / 10,
                            .phi0 = 0.0,
                            .phi1 = kPi / 2,
                            .nmerid = n,
                            .ncirc = n};
  const double ro = 10.02, ri = 9.98;
  const double exact = 2 * kPi / 3 * (ro * ro * ro - ri * ri * ri) * std::cos(kPi / 10) / 4;
  return std::abs(mesh_volume(make_hemisphere(spec)) - exact) / exact;
}

TEST(MakeHemisphere, QuarterSetsLoadPointsAndOutwardZeta) {
  const HemisphereSpec spec{.radius = 10.0,
                            .thickness = 0.04,
                            .hole_angle = kPi / 10,
                            .phi0 = 0.0,
                            .phi1 = kPi / 2,
                            .nmerid = 6,
                            .ncirc = 5,
                            .nz = 1};
  const VolumeMesh mesh = make_hemisphere(spec);
  EXPECT_EQ(mesh.num_nodes(), 7u * 6u * 2u);
  EXPECT_EQ(mesh.num_cells(), 30u);
  expect_consistent(mesh);
  expect_oriented(mesh, "inner", "outer",
                  [](const Eigen::Vector3d& x) { return Eigen::Vector3d(x.normalized()); });
  EXPECT_EQ(mesh.node_sets.at("equator").size(), 6u * 2u);
  EXPECT_EQ(mesh.face_sets.at("hole").size(), 5u);
  EXPECT_EQ(mesh.face_sets.at("phi1").size(), 6u);
  for (auto n : mesh.node_sets.at("equator")) EXPECT_EQ(mesh.points(2, n), 0.0);
  for (auto n : mesh.node_sets.at("hole")) {
    const Eigen::Vector3d x = mesh.points.col(n);
    EXPECT_NEAR(std::acos(x.z() / x.norm()), kPi / 10, 1e-12);
  }
  for (auto n : mesh.node_sets.at("phi0")) EXPECT_EQ(mesh.points(1, n), 0.0);
  for (auto n : mesh.node_sets.at("phi1")) EXPECT_EQ(mesh.points(0, n), 0.0);
  for (auto n : mesh.node_sets.at("outer")) EXPECT_NEAR(mesh.points.col(n).norm(), 10.02, 1e-12);

  ASSERT_TRUE(mesh.node_sets.count("load_x"));
  ASSERT_TRUE(mesh.node_sets.count("load_y"));
  const auto& lx = mesh.node_sets.at("load_x");
  const auto& ly = mesh.node_sets.at("load_y");
  ASSERT_EQ(lx.size(), 2u);  // inner and outer node at (R, 0, 0)
  ASSERT_EQ(ly.size(), 2u);
  for (auto n : lx) {
    EXPECT_EQ(mesh.points(1, n), 0.0);
    EXPECT_EQ(mesh.points(2, n), 0.0);
    EXPECT_NEAR(mesh.points(0, n), 10.0, 0.021);
  }
  for (auto n : ly) {
    EXPECT_EQ(mesh.points(0, n), 0.0);
    EXPECT_EQ(mesh.points(2, n), 0.0);
    EXPECT_NEAR(mesh.points(1, n), 10.0, 0.021);
  }
}

TEST(MakeHemisphere, VolumeConvergesWithRefinement) {
  const double e4 = hemisphere_error(4), e8 = hemisphere_error(8), e16 = hemisphere_error(16);
  EXPECT_GT(e4, e8);
  EXPECT_GT(e8, e16);
  EXPECT_GT(e8 / e16, 3.5);
  EXPECT_LT(e16, 5e-3);
}

TEST(MakeHemisphere, FullAzimuthMergedAndLoadSetsOnlyOnMeridians) {
  const VolumeMesh full = make_hemisphere({.phi0 = 0.0, .phi1 = 2 * kPi, .nmerid = 4, .ncirc = 8});
  EXPECT_EQ(full.num_nodes(), 5u * 8u * 2u);
  EXPECT_EQ(full.node_sets.count("phi0"), 0u);
  expect_consistent(full);
  EXPECT_EQ(full.node_sets.at("load_x").size(), 2u);
  EXPECT_EQ(full.node_sets.at("load_y").size(), 2u);

  const VolumeMesh off = make_hemisphere({.phi0 = 0.1, .phi1 = 1.2});
  EXPECT_EQ(off.node_sets.count("load_x"), 0u);
  EXPECT_EQ(off.node_sets.count("load_y"), 0u);

  const std::string msg = error_message([] { make_hemisphere({.hole_angle = 0.0}); });
  EXPECT_NE(msg.find("HemisphereSpec.hole_angle"), std::string::npos) << msg;
}

// ---------------------------------------------------------------- extruded quads

/// The MacNeal-Harder distorted patch: 0.24 x 0.12 with 4 interior nodes.
Eigen::Matrix2Xd patch_points() {
  Eigen::Matrix2Xd p(2, 8);
  p << 0.0, 0.24, 0.24, 0.0, 0.04, 0.18, 0.16, 0.08,  //
      0.0, 0.0, 0.12, 0.12, 0.02, 0.03, 0.08, 0.08;
  return p;
}
const std::vector<std::array<int, 4>> kPatchQuads = {
    {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}, {4, 5, 6, 7}};

TEST(MakeExtrudedQuads, DistortedPatch) {
  const VolumeMesh mesh = make_extruded_quads(patch_points(), kPatchQuads, 0.001, 1);
  EXPECT_EQ(mesh.num_nodes(), 16u);
  EXPECT_EQ(mesh.num_cells(), 5u);
  EXPECT_NEAR(mesh_volume(mesh), 0.24 * 0.12 * 0.001, 1e-17);
  expect_consistent(mesh, {"boundary_sides", "boundary"});
  expect_oriented(mesh, "bottom", "top",
                  [](const Eigen::Vector3d&) { return Eigen::Vector3d(Eigen::Vector3d::UnitZ()); });
  EXPECT_LT(min_scaled_jacobian(mesh), 0.99);  // really distorted
  EXPECT_GT(min_scaled_jacobian(mesh), 0.0);
  // The boundary: the 4 outer corners in both layers, the 4 outer sides.
  EXPECT_EQ(mesh.node_sets.at("boundary"), (std::vector<std::int32_t>{0, 1, 2, 3, 8, 9, 10, 11}));
  EXPECT_EQ(mesh.face_sets.at("boundary_sides").size(), 4u);
  for (const FaceRef& f : mesh.face_sets.at("boundary_sides")) EXPECT_LT(f.cell, 4);
  for (auto n : mesh.node_sets.at("top")) EXPECT_DOUBLE_EQ(mesh.points(2, n), 0.0005);
  for (auto n : mesh.node_sets.at("bottom")) EXPECT_DOUBLE_EQ(mesh.points(2, n), -0.0005);
}

TEST(MakeExtrudedQuads, TwoLayers) {
  const VolumeMesh mesh = make_extruded_quads(patch_points(), kPatchQuads, 0.002, 2);
  EXPECT_EQ(mesh.num_nodes(), 24u);
  EXPECT_EQ(mesh.num_cells(), 10u);
  EXPECT_EQ(mesh.face_sets.at("boundary_sides").size(), 8u);
  EXPECT_EQ(mesh.node_sets.at("boundary").size(), 12u);
  expect_consistent(mesh, {"boundary_sides", "boundary"});
}

TEST(MakeExtrudedQuads, RejectsClockwiseQuadAndUnusedPoints) {
  auto quads = kPatchQuads;
  quads[4] = {4, 7, 6, 5};
  std::string msg = error_message([&] { make_extruded_quads(patch_points(), quads, 0.001); });
  EXPECT_NE(msg.find("quads[4]"), std::string::npos) << msg;
  EXPECT_NE(msg.find("counter-clockwise"), std::string::npos) << msg;
  Eigen::Matrix2Xd extra(2, 9);
  extra << patch_points(), Eigen::Vector2d(1.0, 1.0);
  msg = error_message([&] { make_extruded_quads(extra, kPatchQuads, 0.001); });
  EXPECT_NE(msg.find("point 8"), std::string::npos) << msg;
}

// ---------------------------------------------------------------- fibres

TEST(Fibres, CircumferentialOnCylinderAndHemisphere) {
  VolumeMesh cyl = make_cylinder_segment({.ncirc = 12, .naxial = 2});
  add_fibres_circumferential(cyl, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 2));
  ASSERT_EQ(cyl.fibres.size(), cyl.num_cells());
  EXPECT_NO_THROW(check_mesh(cyl, "cylinder"));
  for (std::size_t c = 0; c < cyl.num_cells(); ++c) {
    const Eigen::Vector3d x = hex_centroid(cell_coordinates(cyl, c));
    const Eigen::Vector3d etheta = Eigen::Vector3d(-x.y(), x.x(), 0.0).normalized();
    EXPECT_NEAR(cyl.fibres[c].dot(etheta), 1.0, 1e-12);
  }

  VolumeMesh hemi = make_hemisphere({.nmerid = 5, .ncirc = 5});
  add_fibres_circumferential(hemi, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  for (std::size_t c = 0; c < hemi.num_cells(); ++c) {
    const HexCoords x = cell_coordinates(hemi, c);
    EXPECT_NEAR(hemi.fibres[c].norm(), 1.0, 1e-12);
    EXPECT_NEAR(hemi.fibres[c].dot(hex_midsurface_normal(x)), 0.0, 1e-12);  // tangent
    EXPECT_NEAR(hemi.fibres[c].z(), 0.0, 1e-12);                            // a parallel
    EXPECT_GT(hemi.fibres[c].dot(Eigen::Vector3d::UnitZ().cross(hex_centroid(x))), 0.0);
  }
}

TEST(Fibres, ProjectedOntoTheMidSurfaceAndConstant) {
  // A plate tilted around x: the circumferential direction about an axis tilted
  // off the plate normal has an out-of-plane part that must be removed.
  VolumeMesh plate = make_plate({.Lx = 1,
                                 .Ly = 1,
                                 .thickness = 0.01,
                                 .nx = 2,
                                 .ny = 2,
                                 .origin = Eigen::Vector3d(2.0, 0.0, 0.0)});
  add_fibres_circumferential(plate, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 1.0, 1.0));
  for (const auto& f : plate.fibres) {
    EXPECT_NEAR(f.z(), 0.0, 1e-14);
    EXPECT_NEAR(f.norm(), 1.0, 1e-14);
  }
  add_fibres_constant(plate, Eigen::Vector3d(3.0, 4.0, 0.0));
  ASSERT_EQ(plate.fibres.size(), 4u);
  EXPECT_TRUE(plate.fibres[3].isApprox(Eigen::Vector3d(0.6, 0.8, 0.0)));

  VolumeMesh centred = make_plate({.origin = Eigen::Vector3d(-0.5, -0.5, 0.0)});
  const std::string msg = error_message([&] {
    add_fibres_circumferential(centred, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  });
  EXPECT_NE(msg.find("cell 0"), std::string::npos) << msg;
  EXPECT_NE(msg.find("axis"), std::string::npos) << msg;
}

}  // namespace
}  // namespace valvesim::mesh
