// Valve metrics (postprocess/metrics) on shapes and flows with known answers (issue 7).
#include <gtest/gtest.h>

#include "common/mesh/generators.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <numbers>

#include "postprocess/metrics/flow_metrics.hpp"
#include "postprocess/metrics/jet.hpp"
#include "postprocess/metrics/leaflet_stress.hpp"
#include "postprocess/metrics/orifice.hpp"
#include "postprocess/metrics/time_series.hpp"

namespace valvesim::postprocess {
namespace {

constexpr double kPi = std::numbers::pi;

std::vector<Eigen::Vector2d> ellipse(double a, double b, double angle, const Eigen::Vector2d& c,
                                     int n) {
  std::vector<Eigen::Vector2d> p;
  const Eigen::Rotation2Dd r(angle);
  for (int i = 0; i < n; ++i) {
    const double t = 2.0 * kPi * i / n;
    p.push_back(c + r * Eigen::Vector2d(a * std::cos(t), b * std::sin(t)));
  }
  return p;
}

// Shoelace: a unit square, and a regular n-gon of circumradius r, (n / 2) r^2 sin(2 pi / n);
// clockwise order flips the sign.
TEST(Orifice, PolygonAreas) {
  std::vector<Eigen::Vector2d> square{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_DOUBLE_EQ(signed_area(square), 1.0);
  std::reverse(square.begin(), square.end());
  EXPECT_DOUBLE_EQ(signed_area(square), -1.0);
  const auto hexagon = ellipse(2.0, 2.0, 0.3, {5.0, -1.0}, 6);
  EXPECT_NEAR(signed_area(hexagon), 3.0 * 4.0 * std::sin(kPi / 3.0), 1e-12);
}

// The equivalent ellipse of a finely sampled ellipse is that ellipse: semi-axes, centre,
// direction, aspect ratio a / b and eccentricity sqrt(1 - b^2 / a^2); a circle has aspect
// ratio 1 and eccentricity 0; the vertex order does not matter.
TEST(Orifice, EquivalentEllipseOfAnEllipse) {
  const double a = 12.0, b = 7.5, angle = 0.7;
  auto p = ellipse(a, b, angle, {30.0, -20.0}, 4000);
  EquivalentEllipse e = equivalent_ellipse(p);
  EXPECT_NEAR(e.major, a, 1e-4 * a);
  EXPECT_NEAR(e.minor, b, 1e-4 * b);
  EXPECT_NEAR((e.centre - Eigen::Vector2d(30.0, -20.0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(std::abs(e.major_direction.dot(Eigen::Vector2d(std::cos(angle), std::sin(angle)))),
              1.0, 1e-9);
  EXPECT_NEAR(e.aspect_ratio(), a / b, 1e-4);
  EXPECT_NEAR(e.eccentricity(), std::sqrt(1.0 - (b * b) / (a * a)), 1e-4);
  std::reverse(p.begin(), p.end());
  EXPECT_NEAR(equivalent_ellipse(p).major, e.major, 1e-9);
  const EquivalentEllipse circle = equivalent_ellipse(ellipse(10.0, 10.0, 0.0, {0, 0}, 3600));
  EXPECT_NEAR(circle.aspect_ratio(), 1.0, 1e-9);
  EXPECT_NEAR(circle.eccentricity(), 0.0, 1e-4);
  EXPECT_THROW(equivalent_ellipse({{0, 0}, {1, 1}}), std::invalid_argument);
  EXPECT_THROW(equivalent_ellipse({{0, 0}, {1, 1}, {2, 2}}), std::invalid_argument);
}

// The major axis's angle from a frame's x axis: an ellipse stretched along directions at
// 0, 30 and 150 degrees about the axis, in the frame z up and in a tilted one.
TEST(Orifice, MajorAxisAngleFromTheFrameXAxis) {
  for (const Eigen::Vector3d& axis : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.3, -0.5, 0.8)}) {
    const Eigen::Vector3d n = axis.normalized();
    const Eigen::Vector3d x = Eigen::Vector3d(1, 0, 0) - n.x() * n;
    const Eigen::Vector3d ex = x.normalized(), ey = n.cross(ex);
    for (double deg : {0.0, 30.0, 150.0}) {
      const double t = deg * std::numbers::pi / 180;
      Eigen::Matrix3Xd edge(3, 720);
      for (int k = 0; k < 720; ++k) {
        const double s = 2 * std::numbers::pi * k / 720;
        const double u = 2.0 * std::cos(s), v = 1.0 * std::sin(s);  // a = 2, b = 1
        edge.col(k) =
            (u * std::cos(t) - v * std::sin(t)) * ex + (u * std::sin(t) + v * std::cos(t)) * ey;
      }
      const EquivalentEllipse e =
          equivalent_ellipse(orifice_loop({edge}, Eigen::Vector3d::Zero(), n));
      EXPECT_NEAR(e.aspect_ratio(), 2.0, 1e-3);
      const double got = major_axis_angle(e, n, Eigen::Vector3d(1, 0, 0));
      EXPECT_NEAR(std::min(std::abs(got - deg), 180 - std::abs(got - deg)), 0.0, 1e-6)
          << "axis " << n.transpose() << ", " << deg << " deg: " << got;
    }
  }
}

// Three free edges in an arbitrarily placed and tilted valve frame. Fully open, each runs
// along the wall (a circle of radius R) from commissure to commissure: GOA = pi R^2 (the
// 3 x 200-segment polygon: (n / 2) R^2 sin(2 pi / n)). Closed, each runs from its commissure
// to the valve centre and out to the next: GOA = 0.
TEST(Orifice, GeometricOrificeAreaOpenAndClosed) {
  const double radius = 12.5;
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d origin(40.0, -5.0, 110.0), axis = rotation.col(2);
  auto place = [&](double x, double y, double z) {
    return Eigen::Vector3d(origin + rotation * Eigen::Vector3d(x, y, z));
  };
  std::vector<Eigen::Matrix3Xd> open, closed;
  const int per_edge = 200;
  for (int k = 0; k < 3; ++k) {
    Eigen::Matrix3Xd arc(3, per_edge + 1), star(3, 3);
    for (int i = 0; i <= per_edge; ++i) {
      const double t = 2.0 * kPi * (k + static_cast<double>(i) / per_edge) / 3.0;
      arc.col(i) = place(radius * std::cos(t), radius * std::sin(t), 15.0 + 0.5 * std::sin(3 * t));
    }
    const double t0 = 2.0 * kPi * k / 3.0, t1 = 2.0 * kPi * (k + 1) / 3.0;
    star.col(0) = place(radius * std::cos(t0), radius * std::sin(t0), 17.0);
    star.col(1) = place(0.0, 0.0, 8.0);
    star.col(2) = place(radius * std::cos(t1), radius * std::sin(t1), 17.0);
    open.push_back(arc);
    closed.push_back(star);
  }
  const int n = 3 * per_edge;
  EXPECT_NEAR(geometric_orifice_area(open, origin, axis),
              0.5 * n * radius * radius * std::sin(2.0 * kPi / n), 1e-9);
  EXPECT_EQ(orifice_loop(open, origin, axis).size(), static_cast<std::size_t>(n));
  EXPECT_NEAR(geometric_orifice_area(closed, origin, axis), 0.0, 1e-9);
  EXPECT_NEAR(equivalent_ellipse(orifice_loop(open, origin, axis)).aspect_ratio(), 1.0, 1e-6);
}

// ISO 5840 EOA on an ideal jet: Bernoulli dp = rho v^2 / 2 and Q = A v give back A, as
// 51.6 = sqrt(2 x 1333.22 dyn/cm^2 per mmHg) (reference/valve-data.md 4): here A = 2 cm^2,
// v = 200 cm/s, rho = 1.06 g/cm^3 -> Q = 400 ml/s, dp = 21 200 dyn/cm^2 = 15.90 mmHg.
TEST(FlowMetrics, IsoEffectiveOrificeAreaOfAnIdealJet) {
  const double area = 2.0, v = 200.0, rho = 1.06;
  const double dp_mmHg = 0.5 * rho * v * v / 1333.22;
  EXPECT_NEAR(eoa_iso_cm2(area * v, dp_mmHg, rho), area, 1e-3 * area);
  EXPECT_THROW(eoa_iso_cm2(400.0, 0.0, 1.06), std::invalid_argument);
  EXPECT_NEAR(eoa_continuity(450e-6, 1.5), 3.0e-4, 1e-15);
  EXPECT_THROW(eoa_continuity(450e-6, 0.0), std::invalid_argument);
}

// reference/valve-data.md 3: 450 ml/s over a 2.5 cm orifice is a bulk velocity of 0.92 m/s
// and Re ~ 6000-7000 for blood (rho 1050-1060 kg/m^3, mu 3.5 mPa s).
TEST(FlowMetrics, ReynoldsNumberOfPeakSystole) {
  const double d = 0.025, area = kPi * d * d / 4.0;
  EXPECT_NEAR(equivalent_diameter(area), d, 1e-15);
  const double bulk = 450e-6 / area;
  EXPECT_NEAR(bulk, 0.92, 0.005);
  for (double rho : {1050.0, 1060.0}) {
    const double re = reynolds_number(rho, bulk, d, 3.5e-3);
    EXPECT_GT(re, 6000.0);
    EXPECT_LT(re, 7000.0);
  }
}

// The forward-flow RMS of Q(t) = Qp sin(pi t / Ts) on [0, Ts] (the inflow of
// reference/valve-data.md 3) is Qp / sqrt(2); backflow after Ts does not count.
TEST(FlowMetrics, ForwardFlowRmsOfASineWave) {
  std::vector<double> t, q;
  const double qp = 450.0, ts = 0.3;
  for (int i = 0; i <= 4000; ++i) {
    t.push_back(0.4 * i / 4000.0);
    q.push_back(t.back() <= ts ? qp * std::sin(kPi * t.back() / ts) : -20.0);
  }
  EXPECT_NEAR(forward_flow_rms(t, q), qp / std::sqrt(2.0), 1e-3 * qp);
  EXPECT_EQ(forward_flow_rms({0.0, 1.0}, {-1.0, -2.0}), 0.0);
}

// Opening times: on a linear ramp to its maximum the 50 % and 90 % times are exact; a
// series that never reaches the level has none; non-increasing time is an error.
TEST(TimeSeries, OpeningTimesOnARamp) {
  const std::vector<double> t{0.0, 0.01, 0.02, 0.03, 0.04, 0.05};
  const std::vector<double> goa{0.0, 0.6, 1.2, 1.8, 2.4, 2.4};  // cm^2, full at 40 ms
  EXPECT_NEAR(*time_to_fraction_of_max(t, goa, 0.9), 0.036, 1e-12);
  EXPECT_NEAR(*time_to_fraction_of_max(t, goa, 0.5), 0.020, 1e-12);
  EXPECT_FALSE(first_crossing(t, goa, 3.0).has_value());
  EXPECT_DOUBLE_EQ(*first_crossing(t, goa, -1.0), 0.0);
  EXPECT_THROW(first_crossing({0.0, 0.0}, {1.0, 2.0}, 1.5), std::invalid_argument);
}

// A known jet: a Gaussian profile w = V exp(-|r - c|^2 / s^2) of velocities all along one
// direction tilted 10 degrees from the axis, centred 3 mm off it, sampled on a 0.1 mm grid
// of a plane across a tilted, shifted axis. Peak axial velocity V cos 10 deg (at c, a grid
// point), centroid c (the grid is symmetric about it), offset 3 mm, angle 10 deg, the core
// (half maximum) a disc of radius s sqrt(ln 2) with mean axial velocity 0.72 V cos 10 deg
// (the mean of exp(-rho^2) over that disc: (1 - 1/2) / ln 2), flow rate pi s^2 V cos 10 deg.
TEST(Jet, GaussianJetOffTheAxis) {
  const Eigen::Matrix3d frame =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.3, -1.0, 0.2).normalized()).toRotationMatrix();
  const Eigen::Vector3d origin(10.0, 20.0, 30.0), axis = frame.col(2);
  const double v = 1.5, s = 2.0, tilt = 10.0 * kPi / 180.0, h = 0.1;
  const Eigen::Vector3d c = origin + 3.0 * frame.col(0);
  const Eigen::Vector3d direction = std::cos(tilt) * frame.col(2) + std::sin(tilt) * frame.col(1);
  PlaneSamples p;
  const int half = 120;  // +-12 mm
  p.points.resize(3, (2 * half + 1) * (2 * half + 1));
  p.velocity.resizeLike(p.points);
  Eigen::Index k = 0;
  for (int i = -half; i <= half; ++i) {
    for (int j = -half; j <= half; ++j, ++k) {
      const Eigen::Vector3d x = c + i * h * frame.col(0) + j * h * frame.col(1);
      p.points.col(k) = x;
      p.velocity.col(k) = v * std::exp(-(x - c).squaredNorm() / (s * s)) * direction;
      p.area.push_back(h * h);
    }
  }
  const JetMetrics m = jet_metrics(p, origin, axis);
  EXPECT_NEAR(m.peak_velocity, v * std::cos(tilt), 1e-12);
  EXPECT_LT((m.peak_at - c).norm(), 1e-9);
  EXPECT_LT((m.centroid - c).norm(), 1e-9);
  EXPECT_NEAR(m.centroid_offset, 3.0, 1e-9);
  EXPECT_NEAR(m.angle_deg, 10.0, 1e-9);
  EXPECT_NEAR(m.core_area, kPi * s * s * std::log(2.0), 0.02 * m.core_area);
  EXPECT_NEAR(m.core_mean_velocity, 0.5 / std::log(2.0) * v * std::cos(tilt),
              0.01 * m.core_mean_velocity);
  EXPECT_NEAR(m.flow_rate, kPi * s * s * v * std::cos(tilt), 1e-6);
  PlaneSamples backward = p;
  backward.velocity *= -1.0;
  EXPECT_THROW(jet_metrics(backward, origin, axis), std::invalid_argument);
}

// Regions and statistics on a 10 x 4 x 1 strip of hexahedra (a leaflet A of 10 x 4 mm,
// free edge y = 4, commissures its two ends, raphe the cells of 4 < x < 6): with the
// defaults (3 mm, 1 mm) the commissure regions hold 8 cells each (centroids within 3 mm of
// (0 or 10, 4, +-0.2)), the free edge the other 4 cells of the top row, the raphe 6, the
// belly 14. Values x + 10 y at the centroids: maxima 44.5 (all, at (9.5, 3.5)), 41.5 (free
// edge), 30.5 (raphe), 31.5 (belly); the nearest-rank 95th percentile of all 40 values is
// the 38th smallest, 42.5.
TEST(LeafletStress, RegionsAndStatisticsOfAStrip) {
  mesh::PlateSpec spec;
  spec.Lx = 10.0;
  spec.Ly = 4.0;
  spec.thickness = 0.4;
  spec.nx = 10;
  spec.ny = 4;
  mesh::VolumeMesh m = mesh::make_plate(spec);
  std::vector<std::int32_t> all(m.num_cells()), raphe, top, ends;
  std::vector<double> values(m.num_cells());
  for (std::size_t c = 0; c < m.num_cells(); ++c) {
    all[c] = static_cast<std::int32_t>(c);
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    for (std::int32_t n : m.hexes[c]) x += m.points.col(n) / 8.0;
    values[c] = x.x() + 10.0 * x.y();
    if (x.x() > 4.0 && x.x() < 6.0) raphe.push_back(static_cast<std::int32_t>(c));
  }
  for (Eigen::Index n = 0; n < m.points.cols(); ++n) {
    if (std::abs(m.points(1, n) - 4.0) > 1e-12) continue;
    top.push_back(static_cast<std::int32_t>(n));
    if (m.points(0, n) < 1e-12 || m.points(0, n) > 10.0 - 1e-12) {
      ends.push_back(static_cast<std::int32_t>(n));
    }
  }
  m.cell_sets["leaflet-A"] = all;
  m.cell_sets["raphe-A"] = raphe;
  m.node_sets["free-edge-A"] = top;
  m.node_sets["commissures-A"] = ends;

  const std::vector<std::string> regions = leaflet_cell_regions(m, "A");
  std::map<std::string, int> count;
  for (const auto& r : regions) ++count[r];
  EXPECT_EQ(count["commissures"], 16);
  EXPECT_EQ(count["free-edge"], 4);
  EXPECT_EQ(count["raphe"], 6);
  EXPECT_EQ(count["belly"], 14);

  const std::vector<LeafletStress> stats = leaflet_stress_statistics(m, values);
  ASSERT_EQ(stats.size(), 1u);
  EXPECT_EQ(stats[0].leaflet, "A");
  std::map<std::string, RegionStress> by;
  for (const auto& r : stats[0].regions) by[r.region] = r;
  EXPECT_EQ(by["all"].cells, 40u);
  EXPECT_DOUBLE_EQ(by["all"].max, 44.5);
  EXPECT_LT((by["all"].max_at - Eigen::Vector3d(9.5, 3.5, 0.0)).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(by["all"].p95, 42.5);
  EXPECT_DOUBLE_EQ(by["free-edge"].max, 41.5);
  EXPECT_DOUBLE_EQ(by["raphe"].max, 30.5);
  EXPECT_DOUBLE_EQ(by["belly"].max, 31.5);
  EXPECT_THROW(leaflet_cell_regions(m, "B"), std::invalid_argument);
  EXPECT_THROW(leaflet_stress_statistics(m, {1.0}), std::invalid_argument);
  EXPECT_DOUBLE_EQ(nearest_rank_percentile({3.0, 1.0, 2.0}, 0.5), 2.0);
}

}  // namespace
}  // namespace valvesim::postprocess
