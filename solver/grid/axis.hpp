#pragma once
// valvesim::grid::Axis — the cell faces of one direction of a tensor-product Cartesian
// grid: uniform, or a uniform core [core_lo, core_hi] with spacing h and geometric growth
// (ratio r, capped at max_h) from the core edges out to the domain ends. Each outer zone
// is rescaled as a whole so that it ends exactly on the domain boundary; the spacing thus
// changes smoothly (by at most the ratio r) everywhere. No PETSc here.
#include <string>
#include <vector>

#include "common/core/error.hpp"

namespace valvesim::grid {

struct AxisSpec {
  double lo = 0;
  double hi = 1;
  bool periodic = false;
  int cells = 0;  ///< > 0: uniform spacing with this many cells
  // Stretched (cells == 0): uniform core box and geometric growth outside it.
  double core_lo = 0;
  double core_hi = 0;
  double core_spacing = 0;
  double growth_ratio = 1.05;
  double max_spacing = 0;  ///< 0: no cap
};

struct Axis {
  std::vector<double> faces;  ///< n + 1 increasing face coordinates
  bool periodic = false;

  int cells() const { return static_cast<int>(faces.size()) - 1; }
  double lo() const { return faces.front(); }
  double hi() const { return faces.back(); }
  double length() const { return hi() - lo(); }
  double width(int i) const { return faces[i + 1] - faces[i]; }
  double center(int i) const { return 0.5 * (faces[i] + faces[i + 1]); }
  double min_width() const;
  double max_width() const;
  /// Largest ratio of neighbouring cell widths (>= 1).
  double max_ratio() const;
};

/// Builds the faces; inconsistent specs throw Error at `where` (e.g. a core box outside
/// the domain, a growth ratio below 1).
Axis make_axis(const AxisSpec& spec, const ErrorContext& where);

/// `cells` uniform cells on [lo, hi] (tests, benchmarks and programs that build grids).
Axis uniform_axis(double lo, double hi, int cells, bool periodic = false);

}  // namespace valvesim::grid
