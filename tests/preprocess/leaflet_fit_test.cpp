// B-spline patches (bspline_surface.hpp) and the leaflet fit (leaflet_fit.hpp).
#include "preprocess/fit/leaflet_fit.hpp"
#include "common/core/error.hpp"
#include "preprocess/fit/root_fit.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "preprocess/clean/point_cloud_cleaning.hpp"
#include "preprocess/frame/valve_frame.hpp"
#include "preprocess/synth/synthetic_cloud.hpp"
#include "preprocess/synth/valve_anatomy.hpp"
#include "preprocess/verify/surface_distance.hpp"
#include "tests/preprocess/synthetic_input.hpp"

namespace valvesim::preprocess {
namespace {

// The basis functions sum to one and their derivatives match finite differences.
TEST(BSplineSurface, BasisIsAPartitionOfUnityWithConsistentDerivatives) {
  const BSplineSurface s(9, 6);
  std::vector<double> values, ders, plus, minus;
  for (double t : {0.0, 0.03, 0.2, 0.5, 0.77, 0.999, 1.0}) {
    const int first = BSplineSurface::basis(s.knots_u(), 3, 9, t, values, &ders);
    double sum = 0.0;
    for (double v : values) sum += v;
    EXPECT_NEAR(sum, 1.0, 1e-14) << t;
    if (t <= 0.0 || t >= 1.0) continue;
    const double h = 1e-6;
    const int fp = BSplineSurface::basis(s.knots_u(), 3, 9, t + h, plus);
    const int fm = BSplineSurface::basis(s.knots_u(), 3, 9, t - h, minus);
    if (fp != first || fm != first) continue;  // across a knot
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(ders[k], (plus[k] - minus[k]) / (2 * h), 1e-6) << t << " " << k;
    }
  }
}

// Control points on an affine image of their Greville abscissae reproduce that plane
// exactly (linear precision), and the corners are interpolated.
TEST(BSplineSurface, ReproducesAPlaneAndInterpolatesCorners) {
  BSplineSurface s(7, 5);
  auto greville = [](const std::vector<double>& k, int i) {
    return (k[i + 1] + k[i + 2] + k[i + 3]) / 3.0;
  };
  const Eigen::Vector3d o(1, 2, 3), a(4, 0, 1), b(0, 2, -1);
  for (int j = 0; j < 5; ++j) {
    for (int i = 0; i < 7; ++i) {
      s.control(i, j) = o + greville(s.knots_u(), i) * a + greville(s.knots_v(), j) * b;
    }
  }
  for (double u : {0.0, 0.31, 0.5, 1.0}) {
    for (double v : {0.0, 0.12, 0.9, 1.0}) {
      EXPECT_LT((s.point(u, v) - (o + u * a + v * b)).norm(), 1e-12);
      Eigen::Vector3d p, su, sv;
      s.derivatives(u, v, p, su, sv);
      EXPECT_LT((su - a).norm(), 1e-10);
      EXPECT_LT((sv - b).norm(), 1e-10);
    }
  }
  EXPECT_LT((s.point(1, 1) - s.control(6, 4)).norm(), 1e-14);
  EXPECT_NEAR(surface_area(s), a.cross(b).norm(), 1e-10);
}

// A crease: a u knot of multiplicity 3 (clamped_knots with `crease`) makes the patch only C0
// there, so control points on |u - crease| at their Greville abscissae reproduce that V
// exactly (linear precision on each side), with the slope jumping from -1 to +1.
TEST(BSplineSurface, CreaseKnotReproducesAV) {
  const double crease = 0.4;
  const std::vector<double> knots = BSplineSurface::clamped_knots(12, 3, crease);
  ASSERT_EQ(knots.size(), 16u);
  EXPECT_EQ(std::count(knots.begin(), knots.end(), crease), 3);
  BSplineSurface s(knots, 5);
  ASSERT_EQ(s.nu(), 12);
  auto greville = [](const std::vector<double>& k, int i) {
    return (k[i + 1] + k[i + 2] + k[i + 3]) / 3.0;
  };
  for (int j = 0; j < 5; ++j) {
    for (int i = 0; i < 12; ++i) {
      const double g = greville(s.knots_u(), i), h = greville(s.knots_v(), j);
      s.control(i, j) = Eigen::Vector3d(g, h, std::abs(g - crease));
    }
  }
  for (double u : {0.0, 0.1, 0.39, 0.4, 0.41, 0.75, 1.0}) {
    EXPECT_NEAR(s.point(u, 0.3).z(), std::abs(u - crease), 1e-12) << u;
  }
  Eigen::Vector3d p, su, sv;
  s.derivatives(crease - 1e-9, 0.5, p, su, sv);
  EXPECT_NEAR(su.z(), -1.0, 1e-6);
  s.derivatives(crease + 1e-9, 0.5, p, su, sv);
  EXPECT_NEAR(su.z(), 1.0, 1e-6);
  // Knots that are not clamped, or repeat more than the degree, are refused.
  EXPECT_THROW(BSplineSurface({0, 0, 0, 0.5, 1, 1, 1, 1}, 5), std::invalid_argument);
  EXPECT_THROW(BSplineSurface({0, 0, 0, 0, 0.5, 0.5, 0.5, 0.5, 1, 1, 1, 1}, 5),
               std::invalid_argument);
}

// On a clean cloud (no noise, outliers or gaps) the fitted leaflets follow the true
// mid-surfaces far inside the 0.15 mm RMS for noisy clouds.
TEST(LeafletFit, CleanCloudGivesTheTrueLeaflets) {
  const synth::ValveAnatomy anatomy(synth::AnatomyParameters{});
  const synth::CloudParameters p = testing::clean_cloud_parameters();
  const synth::SyntheticCloud cloud = synth::make_synthetic_cloud(anatomy, p);
  const std::vector<CleanedStructure> cleaned = testing::cleaned_structures(cloud);
  std::vector<LeafletPoints> leaflets;
  for (int k = 0; k < anatomy.num_leaflets(); ++k) {
    leaflets.push_back({anatomy.leaflet_name(k), cleaned[static_cast<std::size_t>(k) + 1].points});
  }
  const ValveFrame frame = find_valve_frame(cleaned[0].points, cleaned[0].normals, leaflets);
  const std::vector<LeafletSurfaceFit> fits = fit_leaflet_surfaces(frame, leaflets);
  ASSERT_EQ(fits.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const SurfaceDistance to_truth(anatomy.leaflet_mesh(k, 200, 100).surface);
    double sum = 0.0;
    int n = 0;
    for (int i = 1; i < 40; ++i) {
      for (int j = 1; j < 20; ++j) {
        const double d = to_truth(
            frame.from_frame(fits[static_cast<std::size_t>(k)].surface.point(i / 40.0, j / 20.0)));
        sum += d * d;
        ++n;
      }
    }
    EXPECT_LT(std::sqrt(sum / n), 0.05) << fits[static_cast<std::size_t>(k)].leaflet;
    EXPECT_LT(fits[static_cast<std::size_t>(k)].rms_residual, 0.1);
    EXPECT_EQ(fits[static_cast<std::size_t>(k)].leaflet, anatomy.leaflet_name(k));
  }
}

}  // namespace
}  // namespace valvesim::preprocess

namespace valvesim::preprocess {
namespace {

// The tubular fit reproduces a smooth star-shaped lumen r = 12 + 0.5 cos 3 theta + 0.05 z
// from points on it, periodic across theta = +-pi.
TEST(RootSurfaceFit, ReproducesASmoothLumen) {
  const auto exact = [](double theta, double z) {
    return 12.0 + 0.5 * std::cos(3 * theta) + 0.05 * z;
  };
  Eigen::Matrix3Xd points(3, 6000);
  for (int k = 0; k < 6000; ++k) {
    const double theta = -3.14159 + 6.28318 * ((k * 0.618034) - std::floor(k * 0.618034));
    const double z = -5.0 + 30.0 * (k + 0.5) / 6000.0;
    const double r = exact(theta, z);
    points.col(k) = Eigen::Vector3d(r * std::cos(theta), r * std::sin(theta), z);
  }
  const RootSurfaceFit fit(points);
  EXPECT_LT(fit.rms_residual(), 0.01);
  for (double theta : {-3.14159, -1.0, 0.0, 2.0, 3.14159}) {
    for (double z : {-4.0, 5.0, 24.0}) EXPECT_NEAR(fit.radius(theta, z), exact(theta, z), 0.02);
  }
  EXPECT_NEAR(fit.radius(3.14159265, 10.0), fit.radius(-3.14159265, 10.0), 1e-9);
  EXPECT_THROW(RootSurfaceFit(points.leftCols(100)), Error);
}

}  // namespace
}  // namespace valvesim::preprocess
