#include "postprocess/metrics/jet.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace valvesim::postprocess {

JetMetrics jet_metrics(const PlaneSamples& s, const Eigen::Vector3d& axis_point,
                       const Eigen::Vector3d& axis) {
  const Eigen::Index n = s.points.cols();
  if (n == 0 || s.velocity.cols() != n || static_cast<Eigen::Index>(s.area.size()) != n) {
    throw std::invalid_argument(
        "jet_metrics: needs as many velocities and areas as points, and at least one");
  }
  const Eigen::Vector3d a = axis.normalized();
  JetMetrics m;
  Eigen::Index top = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double ua = s.velocity.col(i).dot(a);
    m.flow_rate += s.area[static_cast<std::size_t>(i)] * ua;
    if (ua > s.velocity.col(top).dot(a)) top = i;
  }
  m.peak_velocity = s.velocity.col(top).dot(a);
  m.peak_at = s.points.col(top);
  if (!(m.peak_velocity > 0.0)) {
    throw std::invalid_argument("jet_metrics: no sample has forward flow along the axis");
  }
  double weight = 0.0;  // the core's flow rate
  Eigen::Vector3d position = Eigen::Vector3d::Zero(), velocity = Eigen::Vector3d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    const double ua = s.velocity.col(i).dot(a);
    if (ua < 0.5 * m.peak_velocity) continue;
    const double area = s.area[static_cast<std::size_t>(i)];
    const double w = area * ua;
    weight += w;
    position += w * s.points.col(i);
    velocity += w * s.velocity.col(i);
    m.core_area += area;
  }
  m.centroid = position / weight;
  const Eigen::Vector3d d = m.centroid - axis_point;
  m.centroid_offset = (d - d.dot(a) * a).norm();
  const Eigen::Vector3d mean = velocity / weight;
  const double along = mean.dot(a), across = (mean - along * a).norm();
  m.angle_deg = std::atan2(across, along) * 180.0 / std::numbers::pi;
  m.core_mean_velocity = weight / m.core_area;
  return m;
}

}  // namespace valvesim::postprocess
