#pragma once
// valvesim::postprocess — leaflet stress statistics by region (issue 7): per leaflet and per
// region, the largest value of a per-cell stress measure (von Mises, maximum principal),
// its 95th percentile and where the largest sits.
//
// Regions of a leaflet mesh made by `valvesim preprocess` (its cell set leaflet-<L> and node
// sets commissures-<L>, free-edge-<L>, cell set raphe-<L>; preprocess/mesh/valve_mesh.hpp),
// in this order of precedence:
//  - commissures: cells whose centroid lies within `commissure_distance` of a commissure
//    node;
//  - free edge: within `free_edge_distance` of a free-edge node;
//  - raphe: the cells of raphe-<L> (a conjoint cusp);
//  - belly: the rest.
// The 95th percentile is the nearest-rank one: the ceil(0.95 n)-th smallest of n values.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "common/mesh/volume_mesh.hpp"

namespace valvesim::postprocess {

struct StressRegionParameters {
  double commissure_distance = 3.0;  ///< in the mesh's length unit (mm for geometry/)
  double free_edge_distance = 1.0;
};

struct RegionStress {
  std::string region;  ///< commissures, free-edge, raphe, belly or all
  std::size_t cells = 0;
  double max = 0.0;
  double p95 = 0.0;
  Eigen::Vector3d max_at = Eigen::Vector3d::Zero();  ///< centroid of the cell of the max
};

struct LeafletStress {
  std::string leaflet;
  std::vector<RegionStress> regions;  ///< "all" first, then the regions with cells
};

/// The region of every cell of leaflet `leaflet` (its cell set leaflet-<leaflet>, in that
/// set's order). Throws std::invalid_argument when the mesh has no such cell set.
std::vector<std::string> leaflet_cell_regions(const mesh::VolumeMesh& mesh,
                                              const std::string& leaflet,
                                              const StressRegionParameters& parameters = {});

/// Statistics of `cell_values` (one per cell of the mesh) for every leaflet (every cell set
/// named leaflet-<L>). Throws std::invalid_argument when the sizes differ.
std::vector<LeafletStress> leaflet_stress_statistics(const mesh::VolumeMesh& mesh,
                                                     const std::vector<double>& cell_values,
                                                     const StressRegionParameters& parameters = {});

/// Nearest-rank percentile (q in (0, 1]) of the values; 0 for none.
double nearest_rank_percentile(std::vector<double> values, double q);

}  // namespace valvesim::postprocess
