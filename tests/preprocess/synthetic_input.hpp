#pragma once
// Test helper: a synthetic cloud split by label and cleaned, as the preprocess stage does.
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "preprocess/clean/point_cloud_cleaning.hpp"
#include "preprocess/synth/synthetic_cloud.hpp"

namespace valvesim::preprocess::testing {

/// A path in a scratch folder of this test process ("valvesim-<suite>-<pid>" under the
/// temporary directory), created if missing.
inline std::filesystem::path scratch_path(const std::string& suite, const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("valvesim-" + suite + "-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

/// Cloud parameters without noise, outliers or missing patches, in the valve frame.
inline synth::CloudParameters clean_cloud_parameters() {
  synth::CloudParameters p;
  p.noise_sigma = 0.0;
  p.outlier_fraction = 0.0;
  p.missing_patches = 0;
  p.pose = synth::PoseMode::identity;
  return p;
}

/// One cleaned structure per label of `cloud` (root first, then the leaflets).
inline std::vector<CleanedStructure> cleaned_structures(const synth::SyntheticCloud& cloud) {
  std::vector<std::vector<Eigen::Vector3d>> by(cloud.label_names.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    by[static_cast<std::size_t>(cloud.labels[i])].push_back(
        cloud.points.col(static_cast<Eigen::Index>(i)));
  }
  std::vector<CleanedStructure> out;
  for (std::size_t s = 0; s < by.size(); ++s) {
    Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(by[s].size()));
    for (std::size_t i = 0; i < by[s].size(); ++i) m.col(static_cast<Eigen::Index>(i)) = by[s][i];
    out.push_back(clean_structure(cloud.label_names[s], m, CleaningParameters{}));
  }
  return out;
}

}  // namespace valvesim::preprocess::testing
