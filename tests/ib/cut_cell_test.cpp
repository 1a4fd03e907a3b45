// Cut-cell mass balance of immersed bodies (grid::ImmersedConstraints::aperture,
// flux_weight, boundary_flux): the face fraction and first moment of a linear level set
// against a fine midpoint quadrature; the apertures of a tilted plane (exact) and of a sphere
// (converging with h) against the exact face fractions; and the balance of a uniform
// flow that moves with a translating body, which the cut cells must hold exactly
// (Seo & Mittal 2011: the geometric conservation law of the cut cells).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <cstdio>
#include <random>

#include "common/mesh/surface_mesh.hpp"
#include "solver/ib/immersed_boundary.hpp"
#include "tests/ib/serial_layout.hpp"

using namespace valvesim;
using valvesim::test::serial_layout;

namespace {

// Midpoint quadrature of [c + p x + q y > 0] and of max(c + p x + q y, 0) over
// [-a, a] x [-b, b], normalised by its area.
std::array<double, 2> quadrature(double c, double p, double q, double a, double b) {
  constexpr int kN = 1500;
  double fraction = 0, moment = 0;
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j) {
      const double x = -a + (i + 0.5) * 2 * a / kN, y = -b + (j + 0.5) * 2 * b / kN;
      const double v = c + p * x + q * y;
      if (v > 0) {
        fraction += 1;
        moment += v;
      }
    }
  return {fraction / (kN * kN), moment / (kN * kN)};
}

ib::ImmersedOptions cut_cells() {
  ib::ImmersedOptions o;
  o.cut_cell = true;
  return o;
}

// Calls f(d, i, x, aperture) for every owned face point of every velocity set.
template <class F>
void for_each_face(const std::array<grid::Axis, 3>& axes, const grid::StaggeredLayout& layout,
                   const grid::ImmersedConstraints& c, F f) {
  for (int d = 0; d < 3; ++d) {
    grid::GridIndex i;
    for (i[2] = 0; i[2] < layout.owned[d].hi[2]; ++i[2])
      for (i[1] = 0; i[1] < layout.owned[d].hi[1]; ++i[1])
        for (i[0] = 0; i[0] < layout.owned[d].hi[0]; ++i[0]) {
          Eigen::Vector3d x;
          for (int e = 0; e < 3; ++e) x[e] = ib::node_coordinate(axes[e], i[e], e == d);
          f(d, i, x, c.aperture[d][static_cast<std::size_t>(layout.readable[d].linear(i))]);
        }
  }
}

}  // namespace

TEST(CutCell, FractionAndMomentOfALinearLevelSetAreExact) {
  // Closed forms against the quadrature (its error ~ 1 / 1500 of the edge).
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 40; ++k) {
    const double a = 0.3 + 0.5 * std::abs(u(rng)), b = 0.3 + 0.5 * std::abs(u(rng));
    Eigen::Vector2d g(u(rng), u(rng));
    if (k % 10 == 0) g = Eigen::Vector2d(0, 1);  // grid-aligned surfaces
    if (k % 10 == 1) g = Eigen::Vector2d(1, 1e-12);
    if (k % 10 == 2) g = Eigen::Vector2d(0, 0);  // a face parallel to the surface
    const double c = 0.8 * u(rng);
    const std::array<double, 2> ref = quadrature(c, g[0], g[1], a, b);
    EXPECT_NEAR(ib::positive_fraction(c, g[0], g[1], a, b), ref[0], 2e-3) << "case " << k;
    EXPECT_NEAR(ib::positive_moment(c, g[0], g[1], a, b), ref[1], 2e-3) << "case " << k;
  }
  // Exact values: a plane through the face centre halves it; a corner cut by the diagonal
  // x + y = 2 a - t of a square of half-width a leaves the triangle t^2 / 2 of 4 a^2.
  EXPECT_NEAR(ib::positive_fraction(0, 0.3, -0.7, 0.5, 0.5), 0.5, 1e-14);
  EXPECT_NEAR(ib::positive_fraction(-(2 * 0.5 - 0.2), 1, 1, 0.5, 0.5), 0.02 / 1.0, 1e-14);
  EXPECT_EQ(ib::positive_fraction(2, 0.5, 0.5, 0.5, 0.5), 1.0);
  EXPECT_EQ(ib::positive_fraction(-2, 0.5, 0.5, 0.5, 0.5), 0.0);
  EXPECT_NEAR(ib::positive_moment(0.25, 0, 0, 0.5, 0.5), 0.25, 1e-14);
  // A plane nearly parallel to the face (the pole of a sphere centred on a grid line, where
  // the normal's tangential parts are rounding errors): the closed forms cancel to 0 there
  // (c / |q| ~ 5e15); the face lies wholly on one side.
  for (double tiny : {1e-17, 3e-16, 1e-13}) {
    EXPECT_EQ(ib::positive_fraction(0.05, tiny, -tiny, 0.05, 0.05), 1.0) << tiny;
    EXPECT_NEAR(ib::positive_moment(0.05, tiny, -tiny, 0.05, 0.05), 0.05, 1e-15) << tiny;
    EXPECT_EQ(ib::positive_fraction(-0.05, tiny, tiny, 0.05, 0.05), 0.0) << tiny;
    EXPECT_EQ(ib::positive_moment(-0.05, tiny, tiny, 0.05, 0.05), 0.0) << tiny;
  }
}

TEST(CutCell, AperturesOfAPlaneAreExactAndThoseOfASphereConverge) {
  // A tilted thin plate spanning the box: its level set is linear on each side, so every
  // face's aperture equals the exact fraction to round-off. A sphere: the faces see its
  // tangent plane, so the aperture error falls with h (curvature h / R).
  const int n = 24;
  const std::array<grid::Axis, 3> axes = {grid::uniform_axis(0, 1, n), grid::uniform_axis(0, 1, n),
                                          grid::uniform_axis(0, 1, n)};
  const grid::StaggeredLayout layout = serial_layout(axes);
  const double h = 1.0 / n, ht = 1.3 * h;
  const Eigen::Vector3d normal = Eigen::Vector3d(0.3, 0.5, 0.81).normalized();
  const Eigen::Vector3d x0(0.51, 0.48, 0.5);
  Eigen::Vector3d u = normal.cross(Eigen::Vector3d::UnitX()).normalized();
  const Eigen::Vector3d v = normal.cross(u);
  ib::Body plate;
  plate.name = "plate";
  plate.kind = ib::SurfaceKind::kThin;
  plate.half_thickness = ht;
  plate.surface = mesh::make_plate_surface(x0 - 1.5 * u - 1.5 * v, 3 * u, 3 * v, 6, 6);
  double worst_plane = 0;
  int cut = 0;
  {
    ib::ImmersedBoundary bodies(axes, layout, {plate}, cut_cells());
    const grid::ImmersedConstraints c = bodies.constraints();
    for_each_face(axes, layout, c,
                  [&](int d, const grid::GridIndex&, const Eigen::Vector3d& x, double a) {
                    const int e1 = (d + 1) % 3, e2 = (d + 2) % 3;
                    const double s = normal.dot(x - x0);
                    const double exact =
                        ib::positive_fraction(s - ht, normal[e1], normal[e2], h / 2, h / 2) +
                        ib::positive_fraction(-s - ht, -normal[e1], -normal[e2], h / 2, h / 2);
                    worst_plane = std::max(worst_plane, std::abs(a - exact));
                    cut += exact > 0 && exact < 1;
                  });
  }
  std::printf("tilted plate: %d cut faces, max |aperture - exact| %.2e\n", cut, worst_plane);
  EXPECT_GT(cut, 1000);
  EXPECT_LT(worst_plane, 1e-9);

  const Eigen::Vector3d centre(0.503, 0.497, 0.511);
  const double radius = 0.3;
  double worst[2];
  for (int level = 0; level < 2; ++level) {
    const int ns = 24 << level;
    const std::array<grid::Axis, 3> sa = {
        grid::uniform_axis(0, 1, ns), grid::uniform_axis(0, 1, ns), grid::uniform_axis(0, 1, ns)};
    const grid::StaggeredLayout sl = serial_layout(sa);
    ib::Body sphere;
    sphere.name = "sphere";
    sphere.surface = mesh::make_sphere_surface(centre, radius, 6);
    ib::ImmersedBoundary bodies(sa, sl, {sphere}, cut_cells());
    const grid::ImmersedConstraints c = bodies.constraints();
    const double hs = 1.0 / ns;
    worst[level] = 0;
    for_each_face(sa, sl, c,
                  [&](int d, const grid::GridIndex&, const Eigen::Vector3d& x, double a) {
                    const int e1 = (d + 1) % 3, e2 = (d + 2) % 3;
                    // The exact fraction of the face outside the sphere, by midpoint quadrature.
                    if (std::abs((x - centre).norm() - radius) > hs) return;
                    constexpr int kQ = 40;
                    int outside = 0;
                    for (int p = 0; p < kQ; ++p)
                      for (int q = 0; q < kQ; ++q) {
                        Eigen::Vector3d y = x;
                        y[e1] += ((p + 0.5) / kQ - 0.5) * hs;
                        y[e2] += ((q + 0.5) / kQ - 0.5) * hs;
                        outside += (y - centre).norm() > radius;
                      }
                    worst[level] = std::max(worst[level], std::abs(a - outside / double(kQ * kQ)));
                  });
    std::printf("sphere, R / h = %.1f: max |aperture - exact| %.4f\n", radius * ns, worst[level]);
  }
  EXPECT_LT(worst[0], 0.08);
  EXPECT_LT(worst[1], 0.65 * worst[0]);
}

TEST(CutCell, UniformFlowMovingWithTheBodyIsDivergenceFree) {
  // A sphere translating at U and the fluid moving with it: every fluid cell's cut-cell
  // balance sum_f A flux_f (+-1) + boundary_flux vanishes, with the flux of each constrained
  // face from its flux weight (u = u_b there) and fluid faces carrying aperture * U.
  const int n = 20;
  const std::array<grid::Axis, 3> axes = {grid::uniform_axis(0, 1, n), grid::uniform_axis(0, 1, n),
                                          grid::uniform_axis(0, 1, n)};
  const grid::StaggeredLayout layout = serial_layout(axes);
  const Eigen::Vector3d velocity(0.7, -0.4, 0.25);
  ib::Body body;
  body.name = "sphere";
  body.surface = mesh::make_sphere_surface(Eigen::Vector3d(0.52, 0.49, 0.5), 0.27, 4);
  body.velocity_field = [velocity](const Eigen::Vector3d&) { return velocity; };
  ib::ImmersedBoundary bodies(axes, layout, {body}, cut_cells());
  const grid::ImmersedConstraints c = bodies.constraints();
  const double h = 1.0 / n;
  double worst = 0, total = 0;
  int cut = 0;
  const grid::IndexBox& cells = layout.readable[3];
  grid::GridIndex i;
  for (i[2] = 0; i[2] < n; ++i[2])
    for (i[1] = 0; i[1] < n; ++i[1])
      for (i[0] = 0; i[0] < n; ++i[0]) {
        const auto k = static_cast<std::size_t>(cells.linear(i));
        if (c.state[3][k] != grid::PointState::kFluid) continue;
        const bool is_cut = c.boundary_flux[k] != 0;
        const double balance = test::uniform_flow_balance(c, layout, velocity, h, i);
        worst = std::max(worst, std::abs(balance));
        total += std::abs(c.boundary_flux[k]);
        cut += is_cut;
      }
  std::printf("%d cut cells, sum |boundary flux| %.3e m^3/s, worst balance %.2e m^3/s\n", cut,
              total, worst);
  EXPECT_GT(cut, 100);
  EXPECT_LT(worst, 1e-14 * velocity.norm() * h * h);
}
