// The synthetic anatomy: geometric contracts of the construction in valve_anatomy.hpp and
// the published ratios it is built from (reference/valve-data.md section 1).
#include "preprocess/synth/valve_anatomy.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "common/core/error.hpp"
#include "common/mesh/surface_mesh.hpp"

namespace valvesim::synth {
namespace {

constexpr double kPi = std::numbers::pi;

struct Variant {
  std::string name;
  AnatomyParameters parameters;
};

std::vector<Variant> variants() {
  std::vector<Variant> out;
  out.push_back({"tav", {}});
  AnatomyParameters unequal;
  unequal.cusp_angles_deg = {100.0, 130.0, 130.0};
  out.push_back({"tav_unequal", unequal});
  AnatomyParameters bav;
  bav.type = ValveType::bav;
  out.push_back({"bav_rl_raphe", bav});
  AnatomyParameters bav_rn = bav;
  bav_rn.fusion = "R-N";
  bav_rn.commissural_angle_deg = 130.0;
  bav_rn.raphe.present = false;
  out.push_back({"bav_rn_130", bav_rn});
  AnatomyParameters two = bav;
  two.bav_type = BavType::two_sinus;
  two.commissural_angle_deg = 175.0;
  out.push_back({"bav_two_sinus", two});
  AnatomyParameters bhv;
  bhv.type = ValveType::bhv;
  out.push_back({"bhv", bhv});
  return out;
}

// gtest prints the variant by its name (not its bytes) in test names and messages.
void PrintTo(const Variant& variant, std::ostream* os) { *os << variant.name; }

class AnatomyVariants : public ::testing::TestWithParam<Variant> {};

INSTANTIATE_TEST_SUITE_P(Valves, AnatomyVariants, ::testing::ValuesIn(variants()),
                         [](const auto& test) { return test.param.name; });

// The attachment line is on the lumen wall (its radius is the wall's at its angle and
// height), and the leaflets meet there.
TEST_P(AnatomyVariants, AttachmentLinesLieOnTheWall) {
  const ValveAnatomy a(GetParam().parameters);
  for (int k = 0; k < a.num_leaflets(); ++k) {
    for (int i = 0; i <= 200; ++i) {
      const Eigen::Vector3d x = a.attachment_point(k, i / 200.0);
      const double theta = std::atan2(x.y(), x.x());
      EXPECT_NEAR(x.head<2>().norm(), a.wall_radius(theta, x.z()), 1e-9) << k << " " << i;
      EXPECT_GE(x.z(), -1e-12);
    }
  }
}

// Every point of every leaflet lies inside the lumen.
TEST_P(AnatomyVariants, LeafletsStayInsideTheLumen) {
  const ValveAnatomy a(GetParam().parameters);
  for (int k = 0; k < a.num_leaflets(); ++k) {
    for (int i = 1; i < 100; ++i) {
      for (int j = 1; j <= 50; ++j) {
        const Eigen::Vector3d x = a.leaflet_point(k, i / 100.0, j / 50.0);
        const double theta = std::atan2(x.y(), x.x());
        EXPECT_LT(x.head<2>().norm(), a.wall_radius(theta, x.z())) << k << " " << i << " " << j;
      }
    }
  }
}

// Leaflets keep to their own sides of the lines from the coaptation point to their two
// commissures (for a bicuspid valve both are the chord between the commissures), so they
// never intersect; at the coaptation point their free edges are half the gap (the
// thickness) from those lines.
TEST_P(AnatomyVariants, LeafletsAreSeparatedByTheCoaptationLines) {
  const ValveAnatomy a(GetParam().parameters);
  const double gap = a.parameters().gap.value_or(a.parameters().thickness);
  const Eigen::Vector2d p = a.coaptation_point();
  for (int k = 0; k < a.num_leaflets(); ++k) {
    const Eigen::Vector3d mid = a.attachment_point(k, 0.5);
    double nearest = 1e9;
    for (double end : {0.0, 1.0}) {
      const Eigen::Vector2d d = (a.leaflet_point(k, end, 0.0).head<2>() - p).normalized();
      const auto side = [&](const Eigen::Vector3d& x) {
        const Eigen::Vector2d r = x.head<2>() - p;
        return d.x() * r.y() - d.y() * r.x();
      };
      const double sign = side(mid) > 0 ? 1.0 : -1.0;
      for (int i = 0; i <= 100; ++i) {
        for (int j = 0; j <= 40; ++j) {
          EXPECT_GE(sign * side(a.leaflet_point(k, i / 100.0, j / 40.0)), -1e-9)
              << GetParam().name << " leaflet " << k << " u " << i << " v " << j;
        }
      }
      nearest = std::min(nearest, sign * side(a.free_edge_point(k, 0.5)));
    }
    EXPECT_GE(nearest, 0.5 * gap - 1e-9) << GetParam().name << " leaflet " << k;
  }
}

// Neighbouring leaflets share their commissure; each leaflet closes on it at u = 0 and 1.
TEST_P(AnatomyVariants, LeafletsMeetAtTheCommissures) {
  const ValveAnatomy a(GetParam().parameters);
  const int n = a.num_leaflets();
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d c2 = a.leaflet_point(k, 1.0, 0.0);
    const Eigen::Vector3d next_c1 = a.leaflet_point((k + 1) % n, 0.0, 0.0);
    EXPECT_LT((c2 - next_c1).norm(), 1e-9);
    EXPECT_NEAR(c2.z(), a.commissure_height(), 1e-9);
    for (double v : {0.25, 0.5, 1.0}) {
      EXPECT_LT((a.leaflet_point(k, 0.0, v) - a.leaflet_point(k, 0.0, 0.0)).norm(), 1e-9);
      EXPECT_LT((a.leaflet_point(k, 1.0, v) - c2).norm(), 1e-9);
    }
  }
}

// The truth triangulations: valid, the leaflet area converged, the root an open tube with
// normals pointing away from the axis.
TEST_P(AnatomyVariants, TruthMeshesAreValid) {
  const ValveAnatomy a(GetParam().parameters);
  for (int k = 0; k < a.num_leaflets(); ++k) {
    const LeafletMesh coarse = a.leaflet_mesh(k, 100, 50), fine = a.leaflet_mesh(k, 400, 200);
    EXPECT_NO_THROW(mesh::check_surface(coarse.surface, "leaflet"));
    const double area = mesh::surface_area(fine.surface);
    EXPECT_NEAR(mesh::surface_area(coarse.surface) / area, 1.0, 2e-3);
  }
  const RootMesh root = a.root_mesh(96, 40);
  EXPECT_NO_THROW(mesh::check_surface(root.surface, "root"));
  EXPECT_FALSE(mesh::is_closed(root.surface));
  EXPECT_EQ(mesh::boundary_vertices(root.surface).size(), 2u * 96u);
  for (std::size_t t = 0; t < root.surface.num_triangles(); t += 7) {
    const auto& tri = root.surface.triangles[t];
    const Eigen::Vector3d c = (root.surface.points.col(tri[0]) + root.surface.points.col(tri[1]) +
                               root.surface.points.col(tri[2])) /
                              3.0;
    const Eigen::Vector3d radial(c.x(), c.y(), 0.0);
    EXPECT_GT(mesh::triangle_normal(root.surface, t).dot(radial), 0.0);
  }
}

// Haj-Ali et al. 2012 (valve-data.md 1): STJ radius 1.1 r at the commissures, largest
// sinus radius 1.4 r at h1 = 0.9 r above the annulus, commissures at 1.4 r.
TEST(ValveAnatomy, RootFollowsHajAliRatios) {
  const ValveAnatomy a(AnatomyParameters{});
  const double r = 12.5;
  EXPECT_DOUBLE_EQ(a.commissure_height(), 1.4 * r);
  EXPECT_NEAR(a.wall_radius(0.0, 0.9 * r), 1.4 * r, 1e-12);  // cusp R is centred on theta = 0
  double largest = 0.0;
  for (int j = 0; j <= 1000; ++j)
    largest = std::max(largest, a.wall_radius(0.0, 17.5 * j / 1000.0));
  EXPECT_NEAR(largest, 1.4 * r, 0.02 * r);
  const double commissure = a.leaflet_theta2(0);
  EXPECT_NEAR(a.wall_radius(commissure, a.commissure_height()), 1.1 * r, 1e-12);
  EXPECT_NEAR(a.wall_radius(kPi / 3.0, 0.0), r, 1e-12);   // any angle, on the annulus
  EXPECT_NEAR(a.wall_radius(1.0, -5.0), r, 1e-12);        // the outflow tract below
  EXPECT_NEAR(a.wall_radius(1.0, 25.0), 1.1 * r, 1e-12);  // the ascending aorta above
}

// Measures of the default tricuspid valve against the published sizes: a leaflet is
// 2.5-4 cm^2 (valve-data.md 5, from 1000-1600 points at 0.5 mm), and the free-edge
// length is 1.24 D (Swanson & Clark, valve-data.md 1) within 10 % (our free edge follows
// Thubrikar's 34 deg inclination instead of a prescribed length).
TEST(ValveAnatomy, TricuspidMeasuresArePlausible) {
  const ValveAnatomy a(AnatomyParameters{});
  for (int k = 0; k < 3; ++k) {
    const double area = mesh::surface_area(a.leaflet_mesh(k, 200, 100).surface);
    EXPECT_GT(area, 250.0);
    EXPECT_LT(area, 400.0);
    EXPECT_NEAR(a.free_edge_length(k) / (1.24 * 25.0), 1.0, 0.10);
  }
  // The coaptation point: the free edge falls tan(34 deg) per mm from the commissures.
  EXPECT_NEAR(a.coaptation_height(), 17.5 - std::tan(34.0 * kPi / 180.0) * 1.1 * 12.5, 1e-9);
}

TEST(ValveAnatomy, GivenFreeEdgeLengthIsMet) {
  AnatomyParameters p;
  p.free_edge_length = 1.24 * 25.0;  // Swanson & Clark
  const ValveAnatomy a(p);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(a.free_edge_length(k), 31.0, 1e-6);
  p.free_edge_length = 20.0;  // shorter than the flat free edge
  EXPECT_THROW({ ValveAnatomy bad(p); }, Error);
}

// A bicuspid valve: the conjoint cusp spans 360 deg - theta_c and is larger for
// theta_c < 180 deg; the fused sinuses keep a vestigial commissure at the given height.
TEST(ValveAnatomy, BicuspidConjointCuspSpansTheRest) {
  AnatomyParameters p;
  p.type = ValveType::bav;
  p.commissural_angle_deg = 140.0;
  const ValveAnatomy a(p);
  ASSERT_EQ(a.num_leaflets(), 2);
  EXPECT_EQ(a.leaflet_name(0), "N");
  EXPECT_EQ(a.leaflet_name(1), "RL");
  EXPECT_NEAR((a.leaflet_theta2(0) - a.leaflet_theta1(0)) * 180 / kPi, 140.0, 1e-9);
  EXPECT_NEAR((a.leaflet_theta2(1) - a.leaflet_theta1(1)) * 180 / kPi, 220.0, 1e-9);
  EXPECT_GT(mesh::surface_area(a.leaflet_mesh(1, 200, 100).surface),
            mesh::surface_area(a.leaflet_mesh(0, 200, 100).surface));
  EXPECT_TRUE(a.has_raphe(1));
  EXPECT_FALSE(a.has_raphe(0));
  bool fused = false;
  for (const Landmark& l : a.landmarks()) {
    if (l.name.rfind("fused-commissure-", 0) == 0) {
      fused = true;
      EXPECT_NEAR(l.position.z(), 0.5 * a.commissure_height(), 1e-9);
    }
  }
  EXPECT_TRUE(fused);
  // The raphe ridge doubles the thickness along its crest.
  EXPECT_NEAR(a.thickness_at(1, 0.5, 0.95), 2.0 * a.leaflet_thickness(1), 1e-9);
  EXPECT_NEAR(a.thickness_at(1, 0.1, 0.95), a.leaflet_thickness(1), 1e-9);
}

TEST(ValveAnatomy, ImpossibleParametersNameTheField) {
  AnatomyParameters p;
  p.cusp_angles_deg = {120.0, 120.0, 100.0};
  try {
    ValveAnatomy a(p);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.where().field, "leaflets.cusp_angles");
    EXPECT_NE(std::string(e.what()).find("360"), std::string::npos);
  }
  p = {};
  p.type = ValveType::bav;
  p.commissural_angle_deg = 100.0;
  EXPECT_THROW({ ValveAnatomy a(p); }, Error);
  p = {};
  p.thicknesses = {0.4, 0.4};
  EXPECT_THROW({ ValveAnatomy a(p); }, Error);
}

}  // namespace
}  // namespace valvesim::synth
