#include "postprocess/metrics/flow_metrics.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace valvesim::postprocess {

double eoa_iso_cm2(double q_rms, double dp_mmHg, double rho) {
  if (!(dp_mmHg > 0.0) || !(rho > 0.0)) {
    throw std::invalid_argument("eoa_iso_cm2: the pressure drop and the density must be positive");
  }
  return q_rms / (51.6 * std::sqrt(dp_mmHg / rho));
}

double eoa_continuity(double flow_rate, double jet_velocity) {
  if (!(jet_velocity > 0.0)) {
    throw std::invalid_argument("eoa_continuity: the jet velocity must be positive");
  }
  return flow_rate / jet_velocity;
}

double reynolds_number(double density, double velocity, double length, double viscosity) {
  if (!(viscosity > 0.0)) throw std::invalid_argument("reynolds_number: viscosity must be > 0");
  return density * velocity * length / viscosity;
}

double equivalent_diameter(double area) { return std::sqrt(4.0 * area / std::numbers::pi); }

double forward_flow_rms(const std::vector<double>& t, const std::vector<double>& q) {
  if (t.size() != q.size()) {
    throw std::invalid_argument("forward_flow_rms: t and q differ in length");
  }
  // Trapezoids of q+^2 over the intervals where q > 0 at both ends, and the part of an
  // interval up to the zero crossing where q changes sign.
  double integral = 0.0, duration = 0.0;
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    const double h = t[i + 1] - t[i];
    const double a = q[i], b = q[i + 1];
    if (a > 0.0 && b > 0.0) {
      integral += 0.5 * h * (a * a + b * b);
      duration += h;
    } else if (a > 0.0 || b > 0.0) {
      const double top = a > 0.0 ? a : b;
      const double fraction = top / (std::abs(a) + std::abs(b));
      integral += 0.5 * h * fraction * top * top;
      duration += h * fraction;
    }
  }
  return duration > 0.0 ? std::sqrt(integral / duration) : 0.0;
}

}  // namespace valvesim::postprocess
