#pragma once
// valvesim::synth — an imaging-like labelled point cloud of a ValveAnatomy.
//
// What 3D echo / CT segmentations look like (reference/valve-data.md 5): points about one
// voxel apart (0.5 mm), Gaussian noise of sigma 0.3-0.6 mm, a thin leaflet rendered as a
// sheet one or two voxels thick, missing patches near the coaptation and the commissures,
// a few outliers, and an arbitrary pose in scanner coordinates. The cloud is generated as
//  1. blue-noise samples of each true surface (area-uniform candidates on the exact
//     surface, kept when no kept sample lies within 0.7 spacing: about one point per
//     spacing^2 of area); leaflet samples are spread across the leaflet's thickness;
//  2. missing patches: every sample within the patch radius of a patch centre is removed
//     (centres drawn among the commissures and the coaptation point);
//  3. Gaussian noise added to each coordinate;
//  4. outliers: a fraction of the points, uniform in the cloud's bounding box grown by
//     3 mm, each with the label of a random structure;
//  5. the pose x -> R x + t (R a uniformly random rotation, t uniform in a box) applied to
//     the points, the true surfaces and the landmarks alike.
// The draws come from std::mt19937_64 engines seeded from `seed` (one for the pose, one for
// everything else) through valvesim's own uniform and normal transforms: the same seed gives
// the same cloud on any platform with the same valvesim version.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "preprocess/synth/valve_anatomy.hpp"

namespace valvesim::synth {

enum class PoseMode { random, identity, given };

struct CloudParameters {
  double spacing = 0.5;      ///< [mm]
  double noise_sigma = 0.3;  ///< [mm]
  double outlier_fraction = 0.02;
  int missing_patches = 1;
  double missing_patch_radius = 2.5;  ///< [mm]
  PoseMode pose = PoseMode::random;
  double max_translation = 50.0;                          ///< random pose: |t_i| <= this [mm]
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();        ///< given pose
  double angle_deg = 0.0;                                 ///< given pose
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  ///< given pose [mm]
  std::uint64_t seed = 1;
};

/// Rigid map from the valve frame to the patient (scanner) frame: x -> rotation x + translation.
struct Pose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return rotation * x + translation; }
  Eigen::Matrix4d matrix() const;
};

struct SyntheticCloud {
  Eigen::Matrix3Xd points;                     ///< patient frame [mm]
  std::vector<int> labels;                     ///< 0 root, 1..n leaflets
  std::vector<std::string> label_names;        ///< "root", "leaflet-R", ...
  std::vector<std::int64_t> outliers;          ///< indexes of the outlier points
  std::vector<Eigen::Vector3d> patch_centres;  ///< missing patches, patient frame
  Pose pose;
  std::size_t removed_by_patches = 0;

  std::size_t size() const { return static_cast<std::size_t>(points.cols()); }
};

/// Generates the cloud; throws Error naming the parameter for non-positive spacing,
/// negative noise, an outlier fraction outside [0, 0.5), and so on.
SyntheticCloud make_synthetic_cloud(const ValveAnatomy& anatomy, const CloudParameters& parameters);

/// The pose make_synthetic_cloud() uses for these parameters (its own engine, seeded from
/// `seed`, so the identity and a random pose sample the same valve-frame cloud).
Pose make_pose(const CloudParameters& parameters);

}  // namespace valvesim::synth
