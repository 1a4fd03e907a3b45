#pragma once
// valvesim::preprocess — cleaning one structure's points with CGAL's point-set processing
// (the only file that includes it; reference/dependencies.md: such a unit costs ~1 min and
// 2.4 GB to compile).
//
// Steps, each reported with its points in and out:
//  1. outliers: a point whose RMS distance to its k nearest neighbours exceeds
//     `outlier_factor` times the cloud's average spacing (CGAL::remove_outliers with
//     threshold_percent 100, CGAL::compute_average_spacing), in two passes: the second
//     with the spacing of the points the first kept;
//  2. denoising: jet smoothing (each point projected on the quadric fitted to its k
//     neighbours; Cazals & Pouget 2005, CGAL::jet_smooth_point_set);
//  3. optional simplification on a grid of cell `simplify_cell` (CGAL::grid_simplify_point_set);
//  4. normals: jet estimate, oriented along a minimum spanning tree
//     (CGAL::jet_estimate_normals, CGAL::mst_orient_normals); points whose normal cannot be
//     oriented are dropped.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace valvesim::preprocess {

struct CleaningParameters {
  int outlier_neighbours = 16;
  double outlier_factor = 3.0;
  bool smooth = true;
  /// Jet-smoothing neighbourhood: 128 points, a ~3 mm radius at 0.5 mm spacing (48 left the
  /// commissure tips up to 0.8 mm off at sigma 0.3 mm; docs/preprocess.md).
  int smoothing_neighbours = 128;
  int normal_neighbours = 24;
  double simplify_cell = 0.0;  ///< 0 = no simplification
};

struct CleaningStep {
  std::string name;
  std::size_t in = 0, out = 0;
  double seconds = 0.0;  ///< wall time of the step
};

struct CleanedStructure {
  std::string structure;
  Eigen::Matrix3Xd points;
  Eigen::Matrix3Xd normals;                ///< unit, consistently oriented
  std::vector<std::int64_t> source_index;  ///< index of each point in the input
  double average_spacing = 0.0;            ///< of the input, before cleaning
  std::vector<CleaningStep> steps;
};

/// CGAL's average distance of each point to its k nearest neighbours, averaged (one k-d
/// tree build and one k-nearest-neighbour query per point: the elementary operation of the
/// cleaning steps, used as the preprocess benchmark's baseline).
double average_spacing(const Eigen::Matrix3Xd& points, int k);

/// Cleans `points` (one structure). Throws Error naming `structure` when fewer than
/// `minimum_points` remain at any step.
CleanedStructure clean_structure(const std::string& structure, const Eigen::Matrix3Xd& points,
                                 const CleaningParameters& parameters,
                                 std::size_t minimum_points = 100);

}  // namespace valvesim::preprocess
