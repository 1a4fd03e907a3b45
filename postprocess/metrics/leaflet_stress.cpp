#include "postprocess/metrics/leaflet_stress.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "common/mesh/hex_geometry.hpp"

namespace valvesim::postprocess {

namespace {

const std::vector<std::int32_t>* find_set(
    const std::map<std::string, std::vector<std::int32_t>>& sets, const std::string& name) {
  const auto it = sets.find(name);
  return it == sets.end() ? nullptr : &it->second;
}

double distance_to_nodes(const mesh::VolumeMesh& m, const std::vector<std::int32_t>* nodes,
                         const Eigen::Vector3d& x) {
  double best = std::numeric_limits<double>::infinity();
  if (nodes == nullptr) return best;
  for (std::int32_t n : *nodes) best = std::min(best, (m.points.col(n) - x).norm());
  return best;
}

}  // namespace

double nearest_rank_percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  const auto rank = static_cast<std::size_t>(std::clamp(
      std::ceil(q * static_cast<double>(values.size())), 1.0, static_cast<double>(values.size())));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(rank - 1),
                   values.end());
  return values[rank - 1];
}

std::vector<std::string> leaflet_cell_regions(const mesh::VolumeMesh& m, const std::string& leaflet,
                                              const StressRegionParameters& p) {
  const auto* cells = find_set(m.cell_sets, "leaflet-" + leaflet);
  if (cells == nullptr) {
    throw std::invalid_argument("leaflet_cell_regions: the mesh has no cell set leaflet-" +
                                leaflet);
  }
  const auto* commissures = find_set(m.node_sets, "commissures-" + leaflet);
  const auto* free_edge = find_set(m.node_sets, "free-edge-" + leaflet);
  const auto* raphe = find_set(m.cell_sets, "raphe-" + leaflet);
  std::vector<std::string> out;
  out.reserve(cells->size());
  for (std::int32_t c : *cells) {
    const Eigen::Vector3d x =
        mesh::hex_centroid(mesh::cell_coordinates(m, static_cast<std::size_t>(c)));
    if (distance_to_nodes(m, commissures, x) <= p.commissure_distance) {
      out.emplace_back("commissures");
    } else if (distance_to_nodes(m, free_edge, x) <= p.free_edge_distance) {
      out.emplace_back("free-edge");
    } else if (raphe != nullptr && std::binary_search(raphe->begin(), raphe->end(), c)) {
      out.emplace_back("raphe");
    } else {
      out.emplace_back("belly");
    }
  }
  return out;
}

std::vector<LeafletStress> leaflet_stress_statistics(const mesh::VolumeMesh& m,
                                                     const std::vector<double>& values,
                                                     const StressRegionParameters& p) {
  if (values.size() != m.num_cells()) {
    throw std::invalid_argument("leaflet_stress_statistics: one value per cell is needed");
  }
  std::vector<LeafletStress> out;
  for (const auto& [name, cells] : m.cell_sets) {
    if (name.rfind("leaflet-", 0) != 0) continue;
    LeafletStress ls;
    ls.leaflet = name.substr(8);
    const std::vector<std::string> regions = leaflet_cell_regions(m, ls.leaflet, p);
    for (const char* r : {"all", "commissures", "free-edge", "raphe", "belly"}) {
      RegionStress rs;
      rs.region = r;
      std::vector<double> v;
      double top = -std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < cells.size(); ++k) {
        if (rs.region != "all" && regions[k] != rs.region) continue;
        const auto c = static_cast<std::size_t>(cells[k]);
        v.push_back(values[c]);
        if (values[c] > top) {
          top = values[c];
          rs.max_at = mesh::hex_centroid(mesh::cell_coordinates(m, c));
        }
      }
      if (v.empty()) continue;
      rs.cells = v.size();
      rs.max = top;
      rs.p95 = nearest_rank_percentile(std::move(v), 0.95);
      ls.regions.push_back(rs);
    }
    out.push_back(std::move(ls));
  }
  return out;
}

}  // namespace valvesim::postprocess
