// The imaging-like cloud: reproducible, with the noise, density, outliers, missing patches
// and pose it was asked for (synthetic_cloud.hpp).
#include "preprocess/synth/synthetic_cloud.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "common/core/error.hpp"
#include "tests/preprocess/synthetic_input.hpp"

namespace valvesim::synth {
namespace {

CloudParameters clean() { return preprocess::testing::clean_cloud_parameters(); }

TEST(SyntheticCloud, SameSeedSameCloudOtherSeedOther) {
  const ValveAnatomy anatomy(AnatomyParameters{});
  CloudParameters p;
  p.seed = 7;
  const SyntheticCloud a = make_synthetic_cloud(anatomy, p), b = make_synthetic_cloud(anatomy, p);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ((a.points - b.points).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_EQ(a.outliers, b.outliers);
  p.seed = 8;
  const SyntheticCloud c = make_synthetic_cloud(anatomy, p);
  EXPECT_TRUE(c.size() != a.size() || (c.points - a.points).cwiseAbs().maxCoeff() > 1.0);
}

// About one point per spacing^2 of true area, no two closer than 0.7 spacing, labels
// matching the structures.
TEST(SyntheticCloud, DensityFollowsTheSpacing) {
  const ValveAnatomy anatomy(AnatomyParameters{});
  const SyntheticCloud cloud = make_synthetic_cloud(anatomy, clean());
  ASSERT_EQ(cloud.label_names.size(), 4u);
  EXPECT_EQ(cloud.label_names[0], "root");
  EXPECT_EQ(cloud.label_names[3], "leaflet-N");
  std::vector<std::size_t> count(4, 0);
  for (int l : cloud.labels) ++count.at(static_cast<std::size_t>(l));
  const double root_area = mesh::surface_area(anatomy.root_mesh(360, 160).surface);
  EXPECT_NEAR(static_cast<double>(count[0]) / (root_area / 0.25), 1.0, 0.01);
  for (int k = 0; k < 3; ++k) {
    const double area = mesh::surface_area(anatomy.leaflet_mesh(k, 200, 100).surface);
    EXPECT_NEAR(static_cast<double>(count[1 + k]) / (area / 0.25), 1.0, 0.01);
  }
  // Nearest neighbours of the first 500 root points, among the root points.
  double mean = 0.0, smallest = 1e9;
  int n = 0;
  for (std::size_t i = 0; i < cloud.size() && n < 500; ++i) {
    if (cloud.labels[i] != 0) continue;
    double nearest = 1e9;
    for (std::size_t j = 0; j < cloud.size(); ++j) {
      if (j == i || cloud.labels[j] != 0) continue;
      nearest = std::min(nearest, (cloud.points.col(static_cast<Eigen::Index>(i)) -
                                   cloud.points.col(static_cast<Eigen::Index>(j)))
                                      .norm());
    }
    mean += nearest;
    smallest = std::min(smallest, nearest);
    ++n;
  }
  mean /= n;
  EXPECT_GE(smallest, 0.7 * 0.5 - 1e-12);
  EXPECT_GT(mean, 0.7 * 0.5);
  EXPECT_LT(mean, 0.5);
}

// Gaussian noise of the given sigma: the root points' distance to the true wall (first
// order: f / |grad f| with f = r - R(theta, z)) has standard deviation sigma.
TEST(SyntheticCloud, NoiseHasTheGivenSigma) {
  const ValveAnatomy anatomy(AnatomyParameters{});
  CloudParameters p = clean();
  p.noise_sigma = 0.3;
  const SyntheticCloud cloud = make_synthetic_cloud(anatomy, p);
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  const double h = 1e-5;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.labels[i] != 0) continue;
    const Eigen::Vector3d x = cloud.points.col(static_cast<Eigen::Index>(i));
    const double r = x.head<2>().norm(), theta = std::atan2(x.y(), x.x());
    const double f = r - anatomy.wall_radius(theta, x.z());
    const double dtheta =
        (anatomy.wall_radius(theta + h, x.z()) - anatomy.wall_radius(theta - h, x.z())) / (2 * h);
    const double dz =
        (anatomy.wall_radius(theta, x.z() + h) - anatomy.wall_radius(theta, x.z() - h)) / (2 * h);
    const double distance = f / std::sqrt(1.0 + dtheta * dtheta / (r * r) + dz * dz);
    sum += distance;
    sum2 += distance * distance;
    ++n;
  }
  ASSERT_GT(n, 3000);
  const double mean = sum / n, sigma = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.02);
  EXPECT_NEAR(sigma / 0.3, 1.0, 0.05);
}

TEST(SyntheticCloud, OutliersAndMissingPatches) {
  const ValveAnatomy anatomy(AnatomyParameters{});
  CloudParameters p = clean();
  p.outlier_fraction = 0.02;
  p.missing_patches = 2;
  p.missing_patch_radius = 3.0;
  const SyntheticCloud cloud = make_synthetic_cloud(anatomy, p);
  EXPECT_NEAR(static_cast<double>(cloud.outliers.size()) / cloud.size(), 0.02, 1e-4);
  ASSERT_EQ(cloud.patch_centres.size(), 2u);
  EXPECT_GT(cloud.removed_by_patches, 50u);
  std::vector<char> outlier(cloud.size(), 0);
  for (auto i : cloud.outliers) outlier[static_cast<std::size_t>(i)] = 1;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (outlier[i]) continue;
    for (const Eigen::Vector3d& c : cloud.patch_centres) {
      EXPECT_GE((cloud.points.col(static_cast<Eigen::Index>(i)) - c).norm(), 3.0);
    }
  }
  p.missing_patches = 5;  // three commissures and the coaptation point: four places
  EXPECT_THROW(make_synthetic_cloud(anatomy, p), Error);
}

// The random pose is a rigid motion of the same valve-frame cloud.
TEST(SyntheticCloud, PoseIsARigidMotion) {
  const ValveAnatomy anatomy(AnatomyParameters{});
  CloudParameters p;
  p.seed = 3;
  p.pose = PoseMode::identity;
  const SyntheticCloud frame = make_synthetic_cloud(anatomy, p);
  p.pose = PoseMode::random;
  const SyntheticCloud posed = make_synthetic_cloud(anatomy, p);
  ASSERT_EQ(frame.size(), posed.size());
  const Pose& pose = posed.pose;
  EXPECT_LT((pose.rotation.transpose() * pose.rotation - Eigen::Matrix3d::Identity()).norm(),
            1e-12);
  EXPECT_NEAR(pose.rotation.determinant(), 1.0, 1e-12);
  EXPECT_GT((pose.rotation - Eigen::Matrix3d::Identity()).norm(), 0.1);
  for (std::size_t i = 0; i < frame.size(); ++i) {
    const auto c = static_cast<Eigen::Index>(i);
    EXPECT_LT((pose.apply(frame.points.col(c)) - posed.points.col(c)).norm(), 1e-9);
  }
  // A given pose.
  p.pose = PoseMode::given;
  p.axis = Eigen::Vector3d(1, 0, 0);
  p.angle_deg = 90.0;
  p.translation = Eigen::Vector3d(1, 2, 3);
  const Pose given = make_pose(p);
  EXPECT_LT((given.apply(Eigen::Vector3d(0, 0, 1)) - Eigen::Vector3d(1, 1, 3)).norm(), 1e-12);
}

TEST(SyntheticCloud, BadParametersNameTheField) {
  const ValveAnatomy anatomy(AnatomyParameters{});
  CloudParameters p;
  p.spacing = 0.0;
  try {
    make_synthetic_cloud(anatomy, p);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.where().field, "cloud.spacing");
  }
  p = {};
  p.outlier_fraction = 0.7;
  EXPECT_THROW(make_synthetic_cloud(anatomy, p), Error);
}

}  // namespace
}  // namespace valvesim::synth
