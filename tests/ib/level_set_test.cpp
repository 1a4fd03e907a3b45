// Level sets of immersed surfaces (solver/ib/level_set.hpp): exact signed distances of
// polyhedra, chord-error bounds for curved shapes, signs far from the band, thin plates,
// moved surfaces, normals, and the pseudo-normal signs at sharp and concave features.
#include "solver/ib/level_set.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <utility>

#include "common/core/error.hpp"
#include "common/mesh/surface_mesh.hpp"

namespace valvesim::ib {
namespace {

using Eigen::Vector3d;

// n nodes per direction, evenly from lo to hi (both included).
NodeBlock uniform_block(double lo, double hi, int n) {
  NodeBlock b;
  for (int i = 0; i < n; ++i) b.x.push_back(lo + (hi - lo) * i / (n - 1));
  b.y = b.x;
  b.z = b.x;
  return b;
}

Vector3d node_point(const NodeBlock& b, std::size_t n) {
  const std::size_t nx = b.x.size(), ny = b.y.size();
  return {b.x[n % nx], b.y[(n / nx) % ny], b.z[n / (nx * ny)]};
}

// Signed distance of x from a closed axis-aligned box [lo, hi]: > 0 outside.
double box_signed_distance(const Vector3d& x, const Vector3d& lo, const Vector3d& hi) {
  const Vector3d below = lo - x, above = x - hi;
  const Vector3d out = below.cwiseMax(above);
  if (out.maxCoeff() > 0) return out.cwiseMax(0.0).norm();
  return out.maxCoeff();  // inside: minus the distance to the nearest face
}

// The closed surface of a union of unit voxels (lattice cells (i, j, k), each of size
// `size`, the first at `origin`): every face between a filled and an empty cell, split into
// two triangles, normal from filled to empty.
mesh::SurfaceMesh voxel_surface(int n, const std::function<bool(int, int, int)>& filled,
                                const Vector3d& origin, double size) {
  const auto in = [&](int i, int j, int k) {
    return i >= 0 && j >= 0 && k >= 0 && i < n && j < n && k < n && filled(i, j, k);
  };
  std::vector<std::int32_t> id((n + 1) * (n + 1) * (n + 1), -1);
  std::vector<Vector3d> pts;
  const auto vertex = [&](int i, int j, int k) {
    std::int32_t& v = id[i + (n + 1) * (j + (n + 1) * k)];
    if (v < 0) {
      v = static_cast<std::int32_t>(pts.size());
      pts.push_back(origin + size * Vector3d(i, j, k));
    }
    return v;
  };
  mesh::SurfaceMesh s;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        if (!in(i, j, k)) continue;
        for (int d = 0; d < 3; ++d)
          for (int dir : {-1, 1}) {
            int c[3] = {i, j, k};
            c[d] += dir;
            if (in(c[0], c[1], c[2])) continue;
            // The face's corners, counter-clockwise seen from outside (along +dir e_d).
            const int u = (d + 1) % 3, w = (d + 2) % 3;
            int base[3] = {i, j, k};
            if (dir > 0) base[d] += 1;
            std::array<std::int32_t, 4> q{};
            const int du[4] = {0, 1, 1, 0}, dw[4] = {0, 0, 1, 1};
            for (int m = 0; m < 4; ++m) {
              int p[3] = {base[0], base[1], base[2]};
              p[u] += du[m];
              p[w] += dw[m];
              q[m] = vertex(p[0], p[1], p[2]);
            }
            if (dir > 0) {
              s.triangles.push_back({q[0], q[1], q[2]});
              s.triangles.push_back({q[0], q[2], q[3]});
            } else {
              s.triangles.push_back({q[0], q[2], q[1]});
              s.triangles.push_back({q[0], q[3], q[2]});
            }
          }
      }
  s.points.resize(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t v = 0; v < pts.size(); ++v) s.points.col(static_cast<Eigen::Index>(v)) = pts[v];
  s.source = "voxel surface";
  return s;
}

mesh::SurfaceMesh flipped(mesh::SurfaceMesh s) {
  for (auto& t : s.triangles) std::swap(t[1], t[2]);
  return s;
}

// Largest distance between an icosphere (vertices on the sphere) and its sphere: R minus
// the smallest distance from the centre to a face plane (the Hausdorff distance bound).
double icosphere_chord_error(const mesh::SurfaceMesh& s, const Vector3d& c, double r) {
  double nearest = r;
  for (std::size_t t = 0; t < s.num_triangles(); ++t) {
    const Vector3d a = s.points.col(s.triangles[t][0]);
    nearest = std::min(nearest, std::abs((a - c).dot(mesh::triangle_normal(s, t))));
  }
  return r - nearest;
}

// phi at x from one closest-point query, as evaluate_level_set computes it.
double phi_at(const SurfaceDistance& d, SurfaceKind kind, double half_thickness,
              const Vector3d& x) {
  const auto c = d.closest(x);
  switch (kind) {
    case SurfaceKind::kSolid:
      return c.side * c.distance;
    case SurfaceKind::kLumen:
      return -c.side * c.distance;
    case SurfaceKind::kThin:
      return c.distance - half_thickness;
  }
  return 0;
}

// Checks a level set against an exact signed distance: band points within `tol`, band
// membership where it is unambiguous, +-band with the exact sign elsewhere. Returns the
// largest band error.
double check_against_exact(const LevelSet& ls, const NodeBlock& b, double band, double tol,
                           const std::function<double(const Vector3d&)>& exact) {
  EXPECT_EQ(ls.phi.size(), b.size());
  EXPECT_EQ(ls.band_of.size(), b.size());
  double worst = 0;
  int wrong_membership = 0, wrong_sign = 0, wrong_band = 0;
  for (std::size_t n = 0; n < b.size(); ++n) {
    const double e = exact(node_point(b, n));
    if (ls.band_of[n] >= 0) {
      const BandPoint& p = ls.band[ls.band_of[n]];
      EXPECT_EQ(p.node, static_cast<std::int32_t>(n));
      EXPECT_EQ(p.phi, ls.phi[n]);
      worst = std::max(worst, std::abs(p.phi - e));
      if (std::abs(p.phi - e) > tol) ++wrong_band;
      if (std::abs(e) > band + tol) ++wrong_membership;
    } else {
      if (std::abs(e) < band - tol) ++wrong_membership;
      if (std::abs(e) > tol && ls.phi[n] != std::copysign(band, e)) ++wrong_sign;
    }
  }
  for (std::size_t i = 1; i < ls.band.size(); ++i) EXPECT_LT(ls.band[i - 1].node, ls.band[i].node);
  EXPECT_EQ(wrong_band, 0) << "band points off the exact distance by more than " << tol;
  EXPECT_EQ(wrong_membership, 0) << "nodes in / out of the band against the exact distance";
  EXPECT_EQ(wrong_sign, 0) << "nodes outside the band with the wrong phi";
  return worst;
}

TEST(LevelSet, SphereMatchesTheExactDistanceWithinTheChordError) {
  const Vector3d c(0.5, 0.5, 0.5);
  const double r = 0.3;
  const auto sphere = mesh::make_sphere_surface(c, r, 3);
  const double chord = icosphere_chord_error(sphere, c, r);
  const NodeBlock b = uniform_block(0, 1, 41);
  const double h = 1.0 / 40, band = 3 * h;
  const SurfaceDistance d(sphere);
  const LevelSet ls = evaluate_level_set(d, {SurfaceKind::kSolid, 0, band}, b);
  const double tol = chord * (1 + 1e-9) + 1e-12;
  const double worst =
      check_against_exact(ls, b, band, tol, [&](const Vector3d& x) { return (x - c).norm() - r; });
  std::printf(
      "sphere R %.2f, 1280 triangles, 41^3 nodes: band points %zu, max |phi - exact| "
      "%.3e, chord error (tolerance) %.3e\n",
      r, ls.band.size(), worst, chord);
  EXPECT_GT(worst, 0.2 * chord);  // the comparison sees the facets, so the bound is tight
  EXPECT_GT(ls.band.size(), 1000u);
}

TEST(LevelSet, SignsFarFromTheBandComeFromEachRegion) {
  // A hollow body (outer sphere, inner sphere flipped): fluid outside and in the cavity.
  const Vector3d c(0.45, 0.5, 0.55);
  mesh::SurfaceMesh shell = mesh::make_sphere_surface(c, 0.4, 3);
  const mesh::SurfaceMesh inner = flipped(mesh::make_sphere_surface(c, 0.2, 3));
  const auto offset = static_cast<std::int32_t>(shell.num_points());
  shell.points.conservativeResize(3, shell.points.cols() + inner.points.cols());
  shell.points.rightCols(inner.points.cols()) = inner.points;
  for (auto t : inner.triangles)
    shell.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  const NodeBlock b = uniform_block(0, 1, 41);
  const double band = 2.0 / 40;
  const LevelSet ls = evaluate_level_set(SurfaceDistance(shell), {SurfaceKind::kSolid, 0, band}, b);
  int checked[3] = {0, 0, 0};
  for (std::size_t n = 0; n < b.size(); ++n) {
    const double rn = (node_point(b, n) - c).norm();
    if (rn < 0.2 - band - 0.01) {
      EXPECT_EQ(ls.phi[n], band) << "cavity";
      ++checked[0];
    } else if (rn > 0.2 + band + 0.01 && rn < 0.4 - band - 0.01) {
      EXPECT_EQ(ls.phi[n], -band) << "body";
      ++checked[1];
    } else if (rn > 0.4 + band + 0.01) {
      EXPECT_EQ(ls.phi[n], band) << "outside";
      ++checked[2];
    }
  }
  EXPECT_GT(checked[0], 100);
  EXPECT_GT(checked[1], 1000);
  EXPECT_GT(checked[2], 1000);

  // The same with flat faces, whose candidate boxes hold no node beyond the band: every
  // region takes its sign from one query. A 3^3 block of voxels without its centre.
  const Vector3d lo(0.125, 0.125, 0.125), hi(0.875, 0.875, 0.875);
  const Vector3d clo(0.375, 0.375, 0.375), chi(0.625, 0.625, 0.625);
  const auto hollow = voxel_surface(
      3, [](int i, int j, int k) { return !(i == 1 && j == 1 && k == 1); }, lo, 0.25);
  const LevelSet lv =
      evaluate_level_set(SurfaceDistance(hollow), {SurfaceKind::kSolid, 0, band}, b);
  const double worst = check_against_exact(lv, b, band, 1e-12, [&](const Vector3d& x) {
    const double outer = box_signed_distance(x, lo, hi), cavity = box_signed_distance(x, clo, chi);
    if (outer > 0) return outer;
    if (cavity < 0) return -cavity;
    return -std::min(-outer, cavity);
  });
  EXPECT_LT(worst, 1e-12);
}

TEST(LevelSet, LumenOfAnOpenTubeIsFluidInside) {
  // The tube runs through the block from z = 0 to z = 1; its normals point outward.
  const double r = 0.3;
  const int segments = 64;
  const auto tube = mesh::make_cylinder_surface({0.5, 0.5, 0}, {0, 0, 1}, r, 1, segments, 8, false);
  const NodeBlock b = uniform_block(0, 1, 33);
  const double band = 3.0 / 32;
  const SurfaceDistance d(tube);
  const LevelSet ls = evaluate_level_set(d, {SurfaceKind::kLumen, 0, band}, b);
  const double chord = r * (1 - std::cos(std::numbers::pi / segments));
  const double worst = check_against_exact(
      ls, b, band, chord * (1 + 1e-9) + 1e-12,
      [&](const Vector3d& x) { return r - std::hypot(x[0] - 0.5, x[1] - 0.5); });
  std::printf("open tube R %.2f, %d segments: max |phi - (R - r)| %.3e, chord error %.3e\n", r,
              segments, worst, chord);
  // Both ends: the end planes are inside the tube's z range.
  const std::size_t nx = b.x.size();
  const std::size_t axis_bottom = 16 + nx * 16, axis_top = axis_bottom + nx * nx * 32;
  EXPECT_EQ(ls.phi[axis_bottom], band);
  EXPECT_EQ(ls.phi[axis_top], band);
  EXPECT_EQ(ls.phi[0], -band);  // a corner of the block, outside the vessel
}

TEST(LevelSet, ThinPlateHasFluidOnBothSides) {
  const double h = 0.05, z0 = 0.5 + 0.3 * h, half = 0.5 * h, band = 3 * h;
  const NodeBlock b = uniform_block(0, 1, 21);
  {
    // A plate through the whole block.
    const auto plate = mesh::make_plate_surface({-0.1, -0.1, z0}, {1.2, 0, 0}, {0, 1.2, 0}, 4, 4);
    const LevelSet ls =
        evaluate_level_set(SurfaceDistance(plate), {SurfaceKind::kThin, half, band}, b);
    check_against_exact(ls, b, band, 1e-12,
                        [&](const Vector3d& x) { return std::abs(x[2] - z0) - half; });
    for (const BandPoint& p : ls.band) {
      const double dz = node_point(b, static_cast<std::size_t>(p.node))[2] - z0;
      EXPECT_EQ(p.side, dz > 0 ? 1 : -1);
      EXPECT_NEAR((p.normal - Vector3d(0, 0, p.side)).norm(), 0, 1e-12);
    }
    for (double phi : ls.phi) EXPECT_GE(phi, -half);
  }
  {
    // A strip x in [0.3, 0.7] with two free edges inside the block.
    const auto strip = mesh::make_plate_surface({0.3, -0.1, z0}, {0.4, 0, 0}, {0, 1.2, 0}, 3, 5);
    const LevelSet ls =
        evaluate_level_set(SurfaceDistance(strip), {SurfaceKind::kThin, half, band}, b);
    const auto nearest = [&](const Vector3d& x) {
      return Vector3d(std::clamp(x[0], 0.3, 0.7), x[1], z0);
    };
    check_against_exact(ls, b, band, 1e-12,
                        [&](const Vector3d& x) { return (x - nearest(x)).norm() - half; });
    for (const BandPoint& p : ls.band) {
      const Vector3d x = node_point(b, static_cast<std::size_t>(p.node));
      EXPECT_NEAR((p.normal - (x - nearest(x)).normalized()).norm(), 0, 1e-9);
    }
    for (std::size_t n = 0; n < b.size(); ++n) {
      if (ls.band_of[n] < 0) {
        EXPECT_EQ(ls.phi[n], band);
      }
    }
  }
}

TEST(LevelSet, MovedSurfaceGivesTheTranslatedLevelSet) {
  const NodeBlock b = uniform_block(0, 1, 33);  // h = 1/32
  const double h = 1.0 / 32, band = 3 * h;
  const auto sphere = mesh::make_sphere_surface({0.4, 0.5, 0.5}, 0.25, 3);
  SurfaceDistance d(sphere);
  const LevelSetSpec spec{SurfaceKind::kSolid, 0, band};
  const LevelSet before = evaluate_level_set(d, spec, b);
  Eigen::Matrix3Xd moved = sphere.points;
  moved.row(0).array() += 2 * h;
  d.update_points(moved);
  EXPECT_EQ(d.surface().points, moved);
  const LevelSet after = evaluate_level_set(d, spec, b);

  const std::size_t nx = b.x.size();
  double worst = 0;
  for (std::size_t n = 0; n < b.size(); ++n) {
    if (n % nx + 2 >= nx) continue;
    worst = std::max(worst, std::abs(after.phi[n + 2] - before.phi[n]));
    if (std::abs(std::abs(before.phi[n]) - band) > 1e-9) {
      EXPECT_EQ(after.band_of[n + 2] >= 0, before.band_of[n] >= 0);
    }
  }
  EXPECT_LT(worst, 1e-12) << "phi(x + 2h e_x) after the move against phi(x) before";

  // The same as a surface built at the moved place.
  mesh::SurfaceMesh at_new_place = sphere;
  at_new_place.points = moved;
  const LevelSet fresh = evaluate_level_set(SurfaceDistance(at_new_place), spec, b);
  ASSERT_EQ(fresh.band.size(), after.band.size());
  for (std::size_t n = 0; n < b.size(); ++n) EXPECT_NEAR(fresh.phi[n], after.phi[n], 1e-14);
}

TEST(LevelSet, NormalsAreUnitAndPointIntoTheFluid) {
  const NodeBlock b = uniform_block(0, 1, 33);
  const double h = 1.0 / 32, band = 3 * h, step = 1e-3 * h;
  const Vector3d c(0.5, 0.5, 0.5);
  struct Case {
    const char* name;
    mesh::SurfaceMesh surface;
    LevelSetSpec spec;
    std::function<Vector3d(const Vector3d&)> into_fluid;  // exact direction
  };
  const std::vector<Case> cases = {
      {"sphere",
       mesh::make_sphere_surface(c, 0.3, 3),
       {SurfaceKind::kSolid, 0, band},
       [&](const Vector3d& x) { return Vector3d((x - c).normalized()); }},
      {"tube",
       mesh::make_cylinder_surface({0.5, 0.5, 0}, {0, 0, 1}, 0.3, 1, 48, 6, false),
       {SurfaceKind::kLumen, 0, band},
       [&](const Vector3d& x) {
         return Vector3d(Vector3d(c[0] - x[0], c[1] - x[1], 0).normalized());
       }},
      {"plate",
       mesh::make_plate_surface({-0.1, -0.1, 0.51}, {1.2, 0, 0}, {0, 1.2, 0}, 3, 3),
       {SurfaceKind::kThin, 0.5 * h, band},
       [&](const Vector3d& x) { return Vector3d(0, 0, x[2] > 0.51 ? 1 : -1); }},
  };
  for (const Case& k : cases) {
    const SurfaceDistance d(k.surface);
    const LevelSet ls = evaluate_level_set(d, k.spec, b);
    double min_alignment = 1, worst_step = 0;
    for (const BandPoint& p : ls.band) {
      const Vector3d x = node_point(b, static_cast<std::size_t>(p.node));
      EXPECT_NEAR(p.normal.norm(), 1, 1e-12) << k.name;
      min_alignment = std::min(min_alignment, p.normal.dot(k.into_fluid(x)));
      // phi changes at rate 1 along the normal. Exactly so on the way to the closest point
      // (the other way a step may cross the medial axis, e.g. at a corner of the polygon):
      // against the normal where phi > 0 (and for kThin), along it where phi < 0.
      const bool thin = k.spec.kind == SurfaceKind::kThin;
      const double distance = thin ? p.phi + k.spec.half_thickness : std::abs(p.phi);
      const double sense = thin || p.phi > 0 ? 1 : -1;
      if (distance > 2 * step) {
        const double back =
            phi_at(d, k.spec.kind, k.spec.half_thickness, x - sense * step * p.normal);
        worst_step = std::max(worst_step, std::abs(p.phi - back - sense * step) / step);
      }
    }
    std::printf("%s: %zu band points, min n . exact direction %.4f, max |dphi/ds - 1| %.2e\n",
                k.name, ls.band.size(), min_alignment, worst_step);
    EXPECT_GT(min_alignment, 0.99) << k.name;
    EXPECT_LT(worst_step, 1e-6) << k.name;
  }
}

TEST(LevelSet, ConcaveVoxelShapesHaveTheExactSignedDistance) {
  // [0, 2]^3 without the octant [1, 2]^3: concave edges, a concave corner and saddle
  // vertices, faces split along arbitrary diagonals. Nodes lie on the face planes.
  const NodeBlock b = uniform_block(-0.5, 2.5, 25);  // h = 0.125
  const double band = 0.4;
  const auto notched = voxel_surface(
      2, [](int i, int j, int k) { return !(i == 1 && j == 1 && k == 1); }, Vector3d::Zero(), 1.0);
  ASSERT_TRUE(mesh::is_closed(notched));
  const SurfaceDistance d(notched);
  const LevelSet ls = evaluate_level_set(d, {SurfaceKind::kSolid, 0, band}, b);
  const Vector3d zero = Vector3d::Zero(), one = Vector3d::Ones(), two = 2 * Vector3d::Ones();
  const auto exact = [&](const Vector3d& x) {
    // Outside: the nearest of the three boxes that make up the body.
    const double outside = std::min({box_signed_distance(x, zero, Vector3d(2, 2, 1)),
                                     box_signed_distance(x, Vector3d(0, 0, 1), Vector3d(1, 2, 2)),
                                     box_signed_distance(x, Vector3d(1, 0, 1), Vector3d(2, 1, 2))});
    if (outside > 0) return outside;
    // In the body: the nearest of the cube's faces and the notch.
    return -std::min(-box_signed_distance(x, zero, two), box_signed_distance(x, one, two));
  };
  check_against_exact(ls, b, band, 1e-12, exact);
  // How often the closest point is on an edge or at a vertex, and how often the normal of
  // the reported triangle alone would give a wrong or undecided sign there.
  int on_feature = 0, naive_fails = 0;
  for (const BandPoint& p : ls.band) {
    if (p.barycentric.minCoeff() > 1e-7) continue;
    ++on_feature;
    const Vector3d x = node_point(b, static_cast<std::size_t>(p.node));
    const auto c = d.closest(x);
    const double naive = (x - c.point).dot(mesh::triangle_normal(notched, c.triangle));
    if (c.distance > 1e-9 && (naive == 0 || (naive > 0) != (exact(x) > 0))) ++naive_fails;
  }
  std::printf(
      "notched cube: %zu band points, %d on edges/vertices, %d where the face normal "
      "alone is wrong or zero\n",
      ls.band.size(), on_feature, naive_fails);
  EXPECT_GT(on_feature, 100);

  // An inverted cube: fluid inside, body all around it; every feature is concave seen
  // from the fluid.
  const auto cube = flipped(voxel_surface(
      1, [](int, int, int) { return true; }, zero, 2.0));
  const LevelSet li = evaluate_level_set(SurfaceDistance(cube), {SurfaceKind::kSolid, 0, band}, b);
  check_against_exact(li, b, band, 1e-12,
                      [&](const Vector3d& x) { return -box_signed_distance(x, zero, two); });
}

TEST(LevelSet, SharpEdgesAndVerticesWhereTheFaceNormalFails) {
  // A regular tetrahedron: dihedral angle 70.5 deg, neighbouring face normals at -1/3. Near
  // an edge with faces f, g, the point x = p + s (a n_f + b n_g) / |.| (b > 3 a) has its
  // closest point p on the edge, yet (x - p) . n_f < 0: f's normal alone says inside.
  mesh::SurfaceMesh tet;
  tet.points.resize(3, 4);
  tet.points << 1, 1, -1, -1,  //
      1, -1, 1, -1,            //
      1, -1, -1, 1;
  tet.triangles = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
  for (auto& t : tet.triangles) {  // outward
    const Vector3d a = tet.points.col(t[0]), bb = tet.points.col(t[1]), cc = tet.points.col(t[2]);
    if ((bb - a).cross(cc - a).dot(a + bb + cc) < 0) std::swap(t[1], t[2]);
  }
  tet.source = "tetrahedron";
  for (const bool inverted : {false, true}) {
    const mesh::SurfaceMesh s = inverted ? flipped(tet) : tet;
    const SurfaceDistance d(s);
    const double expected_side = inverted ? -1 : 1;  // the query points are outside the tet
    int edges = 0, vertices = 0;
    for (std::size_t f = 0; f < 4; ++f)
      for (std::size_t g = f + 1; g < 4; ++g) {
        const Vector3d nf = mesh::triangle_normal(s, f), ng = mesh::triangle_normal(s, g);
        std::vector<std::int32_t> shared;
        for (auto v : s.triangles[f])
          if (std::count(s.triangles[g].begin(), s.triangles[g].end(), v)) shared.push_back(v);
        ASSERT_EQ(shared.size(), 2u);
        const Vector3d p = 0.3 * s.points.col(shared[0]) + 0.7 * s.points.col(shared[1]);
        for (const auto& [a, bw] : {std::pair{1.0, 5.0}, std::pair{5.0, 1.0}}) {
          const Vector3d dir = (expected_side * (a * nf + bw * ng)).normalized();
          const Vector3d x = p + 0.05 * dir;
          const auto c = d.closest(x);
          EXPECT_NEAR((c.point - p).norm(), 0, 1e-12);
          EXPECT_NEAR(c.distance, 0.05, 1e-12);
          const double worse_face =
              std::min(expected_side * (x - p).dot(nf), expected_side * (x - p).dot(ng));
          EXPECT_LT(worse_face, 0) << "the test point must fool one face's normal";
          EXPECT_EQ(c.side, expected_side) << "edge of faces " << f << ", " << g;
          ++edges;
        }
      }
    // Vertex 0: its three faces' normals; a point mostly along two of them.
    std::vector<Vector3d> normals;
    for (std::size_t f = 0; f < 4; ++f)
      if (std::count(s.triangles[f].begin(), s.triangles[f].end(), 0))
        normals.push_back(mesh::triangle_normal(s, f));
    ASSERT_EQ(normals.size(), 3u);
    for (int skip = 0; skip < 3; ++skip) {
      Vector3d dir = Vector3d::Zero();
      for (int f = 0; f < 3; ++f) dir += (f == skip ? 0.05 : 1.0) * normals[f];
      dir = (expected_side * dir).normalized();
      const Vector3d x = s.points.col(0) + 0.05 * dir;
      const auto c = d.closest(x);
      EXPECT_NEAR((c.point - s.points.col(0)).norm(), 0, 1e-12);
      EXPECT_LT(expected_side * dir.dot(normals[skip]), 0) << "must fool the skipped face";
      EXPECT_EQ(c.side, expected_side) << "vertex 0, skipped face " << skip;
      EXPECT_NEAR((c.pseudo_normal - (normals[0] + normals[1] + normals[2]).normalized()).norm(), 0,
                  1e-12);
      ++vertices;
    }
    EXPECT_EQ(edges, 12);
    EXPECT_EQ(vertices, 3);
  }
}

TEST(LevelSet, ClosestReportsTheFeatureAndItsPseudoNormal) {
  const auto cube = voxel_surface(
      1, [](int, int, int) { return true; }, Vector3d::Zero(), 1.0);
  SurfaceDistance d(cube);
  // Face interior, edge, vertex: pseudo-normal, barycentric, distance and side.
  const auto face = d.closest({0.3, 0.6, 1.5});
  EXPECT_NEAR(face.distance, 0.5, 1e-14);
  EXPECT_NEAR((face.pseudo_normal - Vector3d(0, 0, 1)).norm(), 0, 1e-14);
  EXPECT_EQ(face.side, 1);
  const auto& t = cube.triangles[face.triangle];
  const Vector3d rebuilt = face.barycentric[0] * cube.points.col(t[0]) +
                           face.barycentric[1] * cube.points.col(t[1]) +
                           face.barycentric[2] * cube.points.col(t[2]);
  EXPECT_NEAR((rebuilt - face.point).norm(), 0, 1e-14);
  EXPECT_NEAR(face.barycentric.sum(), 1, 1e-14);

  const auto edge = d.closest({1.2, 0.4, 1.3});
  EXPECT_NEAR((edge.point - Vector3d(1, 0.4, 1)).norm(), 0, 1e-14);
  EXPECT_NEAR((edge.pseudo_normal - Vector3d(1, 0, 1).normalized()).norm(), 0, 1e-14);

  const auto vertex = d.closest({-0.1, -0.1, 0.0});  // in the plane of the bottom face
  EXPECT_NEAR(vertex.point.norm(), 0, 1e-14);
  EXPECT_NEAR((vertex.pseudo_normal + Vector3d(1, 1, 1).normalized()).norm(), 0, 1e-14);
  EXPECT_EQ(vertex.side, 1);

  const auto inside = d.closest({0.5, 0.5, 0.45});
  EXPECT_EQ(inside.side, -1);
  EXPECT_NEAR(inside.distance, 0.45, 1e-14);

  // Moving keeps the tree usable; the moved-from object is not used.
  SurfaceDistance moved(std::move(d));
  EXPECT_NEAR(moved.closest({0.3, 0.6, 1.5}).distance, 0.5, 1e-14);
  SurfaceDistance other(mesh::make_sphere_surface(Vector3d::Zero(), 1, 1));
  other = std::move(moved);
  EXPECT_NEAR(other.closest({0.3, 0.6, 1.5}).distance, 0.5, 1e-14);
  EXPECT_EQ(other.surface().num_triangles(), 12u);
}

TEST(LevelSet, InvalidInputIsReportedWithAFix) {
  const auto sphere = mesh::make_sphere_surface({0.5, 0.5, 0.5}, 0.3, 1);
  SurfaceDistance d(sphere);
  const NodeBlock b = uniform_block(0, 1, 5);
  EXPECT_THROW(evaluate_level_set(d, {SurfaceKind::kSolid, 0, 0}, b), Error);
  EXPECT_THROW(evaluate_level_set(d, {SurfaceKind::kSolid, 0.01, 0.1}, b), Error);
  EXPECT_THROW(evaluate_level_set(d, {SurfaceKind::kThin, 0, 0.1}, b), Error);
  NodeBlock unsorted = b;
  std::swap(unsorted.y[1], unsorted.y[2]);
  EXPECT_THROW(evaluate_level_set(d, {SurfaceKind::kSolid, 0, 0.1}, unsorted), Error);
  NodeBlock empty = b;
  empty.z.clear();
  EXPECT_THROW(evaluate_level_set(d, {SurfaceKind::kSolid, 0, 0.1}, empty), Error);
  EXPECT_THROW(d.update_points(Eigen::Matrix3Xd::Zero(3, 4)), Error);
  EXPECT_THROW(d.update_points(Eigen::Matrix3Xd::Zero(3, sphere.points.cols())), Error);
  // The failed updates left the surface as it was.
  EXPECT_EQ(d.surface().points, sphere.points);
  EXPECT_NEAR(d.closest({0.5, 0.5, 1.0}).distance, 0.2, 0.05);

  // An open vessel that ends inside the block: fluid and body meet beyond its ends.
  const auto short_tube =
      mesh::make_cylinder_surface({0.5, 0.5, 0.3}, {0, 0, 1}, 0.3, 0.4, 32, 4, false);
  try {
    evaluate_level_set(SurfaceDistance(short_tube), {SurfaceKind::kLumen, 0, 0.05},
                       uniform_block(0, 1, 41));
    ADD_FAILURE() << "no error for a vessel that ends inside the block";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("does not separate fluid from body"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace valvesim::ib
