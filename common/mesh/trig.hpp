#pragma once
// Internal to valvesim_mesh: trigonometry for the shape generators.
#include <cmath>
#include <utility>

namespace valvesim::mesh::detail {

/// cos and sin with round-off below 1e-15 snapped to zero, so points on the axes of
/// symmetry (quarter turns) lie exactly on them.
inline std::pair<double, double> cos_sin(double angle) {
  double c = std::cos(angle);
  double s = std::sin(angle);
  if (std::abs(c) < 1e-15) c = 0.0;
  if (std::abs(s) < 1e-15) s = 0.0;
  return {c, s};
}

}  // namespace valvesim::mesh::detail
