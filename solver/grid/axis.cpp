#include "solver/grid/axis.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>

namespace valvesim::grid {

double Axis::min_width() const {
  double w = width(0);
  for (int i = 1; i < cells(); ++i) w = std::min(w, width(i));
  return w;
}

double Axis::max_width() const {
  double w = width(0);
  for (int i = 1; i < cells(); ++i) w = std::max(w, width(i));
  return w;
}

double Axis::max_ratio() const {
  double r = 1;
  for (int i = 1; i < cells(); ++i) {
    const double q = width(i) / width(i - 1);
    r = std::max(r, std::max(q, 1 / q));
  }
  return r;
}

namespace {

// Widths of a zone of given length that grows from `h` by `ratio` per cell (capped at
// `cap`), rescaled to fill the zone exactly. Empty for a zone of zero length.
std::vector<double> growth_zone(double length, double h, double ratio, double cap) {
  std::vector<double> w;
  if (length <= 1e-14 * h) return w;
  double sum = 0;
  double next = h * ratio;
  while (sum < length) {
    const double step = cap > 0 ? std::min(next, cap) : next;
    // Stop before a last cell that would be much smaller than its neighbour.
    if (sum + 0.5 * step >= length && !w.empty()) break;
    w.push_back(step);
    sum += step;
    next = step * ratio;
  }
  const double s = length / sum;
  for (double& x : w) x *= s;
  return w;
}

}  // namespace

Axis make_axis(const AxisSpec& spec, const ErrorContext& where) {
  if (!(spec.hi > spec.lo)) {
    throw Error(fmt::format("the domain end {} is not above its start {}", spec.hi, spec.lo), where,
                "give the box as [min, max] with max > min");
  }
  Axis axis;
  axis.periodic = spec.periodic;
  const double length = spec.hi - spec.lo;
  if (spec.cells > 0) {
    axis.faces.resize(spec.cells + 1);
    for (int i = 0; i <= spec.cells; ++i) axis.faces[i] = spec.lo + length * i / spec.cells;
    axis.faces.back() = spec.hi;
    return axis;
  }
  if (spec.periodic) {
    throw Error("a periodic direction must be uniform", where,
                "give `cells` for this direction instead of a stretched core");
  }
  if (!(spec.core_spacing > 0)) {
    throw Error("neither a cell count nor a core spacing is given", where,
                "give `cells: N` (uniform) or `core: [lo, hi]` with `spacing: h`");
  }
  if (spec.core_lo < spec.lo || spec.core_hi > spec.hi || !(spec.core_hi > spec.core_lo)) {
    throw Error(fmt::format("the core [{}, {}] is not inside the domain [{}, {}]", spec.core_lo,
                            spec.core_hi, spec.lo, spec.hi),
                where, "give a core box inside the domain with max > min");
  }
  if (!(spec.growth_ratio >= 1.0) || spec.growth_ratio > 1.5) {
    throw Error(fmt::format("growth ratio {} is outside [1, 1.5]", spec.growth_ratio), where,
                "use a ratio between 1.02 and 1.1 for second-order accuracy");
  }
  if (spec.max_spacing > 0 && spec.max_spacing < spec.core_spacing) {
    throw Error("the maximum spacing is below the core spacing", where,
                "give max_spacing >= spacing, or 0 for no cap");
  }
  const int ncore =
      std::max(1, static_cast<int>(std::lround((spec.core_hi - spec.core_lo) / spec.core_spacing)));
  const double h = (spec.core_hi - spec.core_lo) / ncore;
  const auto left = growth_zone(spec.core_lo - spec.lo, h, spec.growth_ratio, spec.max_spacing);
  const auto right = growth_zone(spec.hi - spec.core_hi, h, spec.growth_ratio, spec.max_spacing);
  axis.faces.push_back(spec.lo);
  double x = spec.lo;
  for (auto it = left.rbegin(); it != left.rend(); ++it) axis.faces.push_back(x += *it);
  axis.faces.back() = spec.core_lo;
  if (left.empty()) axis.faces.back() = spec.core_lo;
  for (int i = 1; i <= ncore; ++i) axis.faces.push_back(spec.core_lo + h * i);
  x = spec.core_hi;
  for (double w : right) axis.faces.push_back(x += w);
  axis.faces.back() = spec.hi;
  return axis;
}

Axis uniform_axis(double lo, double hi, int cells, bool periodic) {
  AxisSpec s;
  s.lo = lo;
  s.hi = hi;
  s.cells = cells;
  s.periodic = periodic;
  return make_axis(s, {});
}

}  // namespace valvesim::grid
