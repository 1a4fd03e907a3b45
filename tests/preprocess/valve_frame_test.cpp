// The valve frame and landmarks (valve_frame.hpp) on synthetic clouds, where the truth is
// known; the verification suite (`valvesim verify preprocess`) checks the noisy, posed
// patients against issue 6's tolerances.
#include "preprocess/frame/valve_frame.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "common/core/error.hpp"
#include "preprocess/clean/point_cloud_cleaning.hpp"
#include "preprocess/synth/synthetic_cloud.hpp"
#include "preprocess/synth/valve_anatomy.hpp"
#include "tests/preprocess/synthetic_input.hpp"

namespace valvesim::preprocess {
namespace {

struct Prepared {
  CleanedStructure root;
  std::vector<LeafletPoints> leaflets;
  synth::SyntheticCloud cloud;
};

Prepared prepare(const synth::ValveAnatomy& anatomy, const synth::CloudParameters& p) {
  Prepared out;
  out.cloud = synth::make_synthetic_cloud(anatomy, p);
  std::vector<CleanedStructure> cleaned = testing::cleaned_structures(out.cloud);
  out.root = std::move(cleaned[0]);
  for (std::size_t s = 1; s < cleaned.size(); ++s) {
    out.leaflets.push_back({anatomy.leaflet_name(static_cast<int>(s) - 1), cleaned[s].points});
  }
  return out;
}

double worst(const std::vector<Eigen::Vector3d>& truth, const std::vector<NamedPoint>& found) {
  double w = 0.0;
  for (const auto& t : truth) {
    double nearest = 1e9;
    for (const auto& f : found) nearest = std::min(nearest, (f.position - t).norm());
    w = std::max(w, nearest);
  }
  return w;
}

// A clean cloud (no noise, outliers or gaps) in the valve frame: the axis, the annulus and
// the landmarks come out close to the construction's.
TEST(ValveFrame, CleanTricuspidCloudGivesTheTrueFrame) {
  const synth::ValveAnatomy anatomy(synth::AnatomyParameters{});
  const synth::CloudParameters p = testing::clean_cloud_parameters();
  const Prepared in = prepare(anatomy, p);
  const ValveFrame f = find_valve_frame(in.root.points, in.root.normals, in.leaflets);
  EXPECT_GT(f.axis.z(), 0.9999);  // ventricle -> aorta
  EXPECT_LT(f.annulus_centre.norm(), 0.1);
  EXPECT_NEAR(f.annulus_diameter, 25.0, 0.05);
  ASSERT_EQ(f.commissures.size(), 3u);
  ASSERT_EQ(f.nadirs.size(), 3u);
  std::vector<Eigen::Vector3d> commissures, nadirs;
  for (const auto& l : anatomy.landmarks()) {
    if (l.name.rfind("commissure-", 0) == 0) commissures.push_back(l.position);
    if (l.name.rfind("nadir-", 0) == 0) nadirs.push_back(l.position);
  }
  EXPECT_LT(worst(commissures, f.commissures), 0.4);
  EXPECT_LT(worst(nadirs, f.nadirs), 0.2);
  // Landmark names follow the leaflets met in increasing angle.
  for (const auto& c : f.commissures) EXPECT_EQ(c.name.rfind("commissure-", 0), 0u);
  // The frame maps the annulus centre to the origin and the axis to z.
  EXPECT_LT(f.to_frame(f.annulus_centre).norm(), 1e-12);
  EXPECT_NEAR(f.to_frame(f.annulus_centre + f.annulus_normal).z(), 1.0, 1e-12);
}

// The same valve turned upside down (the aorta toward -z): the axis still points from the
// ventricle to the aorta; and a fused bicuspid valve gives two commissures and three nadirs.
TEST(ValveFrame, OrientationAndBicuspidLandmarks) {
  synth::AnatomyParameters a;
  a.type = synth::ValveType::bav;
  const synth::ValveAnatomy anatomy(a);
  synth::CloudParameters p;
  p.pose = synth::PoseMode::given;
  p.axis = Eigen::Vector3d(1, 0, 0);
  p.angle_deg = 180.0;
  const Prepared in = prepare(anatomy, p);
  const ValveFrame f = find_valve_frame(in.root.points, in.root.normals, in.leaflets);
  EXPECT_LT(f.axis.z(), -0.999);
  EXPECT_EQ(f.commissures.size(), 2u);
  EXPECT_EQ(f.nadirs.size(), 3u);
  EXPECT_NEAR(f.annulus_diameter, 25.0, 0.5);
  // The conjoint cusp's two sinuses meet in its vestigial commissure.
  ASSERT_EQ(f.fused_commissures.size(), 1u);
  EXPECT_EQ(f.fused_commissures[0].name, "fused-commissure-" + anatomy.leaflet_name(1));
  for (const auto& l : anatomy.landmarks()) {
    if (l.name.rfind("fused-commissure-", 0) != 0) continue;
    EXPECT_LT((f.fused_commissures[0].position - in.cloud.pose.apply(l.position)).norm(), 1.0);
  }
}

TEST(ValveFrame, TooFewPointsNameTheStructure) {
  const Eigen::Matrix3Xd few = Eigen::Matrix3Xd::Random(3, 50);
  try {
    find_valve_frame(few, few, {});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.where().field, "root");
  }
}

// Cleaning removes the outliers and keeps the surface points.
TEST(PointCloudCleaning, RemovesOutliersKeepsTheSurface) {
  const synth::ValveAnatomy anatomy(synth::AnatomyParameters{});
  synth::CloudParameters p;
  p.outlier_fraction = 0.02;
  p.missing_patches = 0;
  p.pose = synth::PoseMode::identity;
  const synth::SyntheticCloud cloud = synth::make_synthetic_cloud(anatomy, p);
  std::vector<char> outlier(cloud.size(), 0);
  for (auto i : cloud.outliers) outlier[static_cast<std::size_t>(i)] = 1;
  // The root's points and the indexes they had.
  std::vector<std::int64_t> index;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.labels[i] == 0) index.push_back(static_cast<std::int64_t>(i));
  }
  Eigen::Matrix3Xd root(3, static_cast<Eigen::Index>(index.size()));
  std::size_t outliers_in = 0;
  for (std::size_t k = 0; k < index.size(); ++k) {
    root.col(static_cast<Eigen::Index>(k)) = cloud.points.col(index[k]);
    outliers_in += outlier[static_cast<std::size_t>(index[k])];
  }
  const CleanedStructure c = clean_structure("root", root, CleaningParameters{});
  std::size_t outliers_kept = 0, surface_kept = 0;
  const synth::RootMesh truth = anatomy.root_mesh(360, 200);  // vertices ~0.25 mm apart
  for (std::int64_t k : c.source_index) {
    if (outlier[static_cast<std::size_t>(index[static_cast<std::size_t>(k)])]) {
      // An outlier close to the wall cannot be told from noise: a point d from the surface
      // has an RMS distance of about sqrt(d^2 + 0.8^2) mm to its 16 nearest neighbours at
      // 0.5 mm spacing, removed above 3 x 0.8 mm: d > 2.3 mm. Count those beyond 3 mm.
      const Eigen::Vector3d x = root.col(k);
      const double off = (truth.surface.points.colwise() - x).colwise().norm().minCoeff();
      outliers_kept += off > 3.0;
    } else {
      ++surface_kept;
    }
  }
  EXPECT_EQ(outliers_kept, 0u);
  EXPECT_GT(static_cast<double>(surface_kept),
            0.99 * static_cast<double>(index.size() - outliers_in));
  ASSERT_EQ(c.steps.size(), 3u);
  EXPECT_EQ(c.steps[0].name, "outlier removal");
  // Normals are unit, and on the outflow tract (a cylinder) perpendicular to the axis on
  // average (noise sigma 0.3 mm tilts single ones).
  double tilt = 0.0;
  int n = 0;
  for (Eigen::Index i = 0; i < c.normals.cols(); ++i) {
    EXPECT_NEAR(c.normals.col(i).norm(), 1.0, 1e-9);
    if (c.points(2, i) < -2.0 && c.points(2, i) > -6.0) {
      tilt += std::abs(c.normals(2, i));
      ++n;
    }
  }
  ASSERT_GT(n, 500);
  EXPECT_LT(tilt / n, 0.08);
}

TEST(PointCloudCleaning, TooFewPointsIsAnError) {
  EXPECT_THROW(clean_structure("leaflet-R", Eigen::Matrix3Xd::Random(3, 40), CleaningParameters{}),
               Error);
}

}  // namespace
}  // namespace valvesim::preprocess
