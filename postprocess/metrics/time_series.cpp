#include "postprocess/metrics/time_series.hpp"

#include <algorithm>
#include <stdexcept>

namespace valvesim::postprocess {

std::optional<double> first_crossing(const std::vector<double>& t, const std::vector<double>& y,
                                     double level) {
  if (t.size() != y.size()) {
    throw std::invalid_argument("first_crossing: t and y differ in length");
  }
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    if (!(t[i + 1] > t[i])) throw std::invalid_argument("first_crossing: t must increase");
  }
  if (t.empty()) return std::nullopt;
  if (y.front() >= level) return t.front();
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    if (y[i] < level && y[i + 1] >= level) {
      const double w = (level - y[i]) / (y[i + 1] - y[i]);
      return t[i] + w * (t[i + 1] - t[i]);
    }
  }
  return std::nullopt;
}

std::optional<double> time_to_fraction_of_max(const std::vector<double>& t,
                                              const std::vector<double>& y, double fraction) {
  if (y.empty()) return std::nullopt;
  const double top = *std::max_element(y.begin(), y.end());
  if (!(top > 0.0)) return std::nullopt;
  return first_crossing(t, y, fraction * top);
}

}  // namespace valvesim::postprocess
