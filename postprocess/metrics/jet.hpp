#pragma once
// valvesim::postprocess — the jet through a plane across the flow (issue 7): samples of the
// velocity on the plane (points, velocity vectors, the area each stands for) and the valve
// axis through the plane. Definitions (docs/metrics.md):
//  - axial velocity u_a = u . n, n the unit axis (ventricle -> aorta);
//  - flow rate Q = sum area_i u_a,i over all samples;
//  - peak jet velocity: the largest u_a;
//  - jet core: the samples with u_a >= half the peak (the half-maximum contour);
//  - jet centroid: the core's flow-weighted mean position (weights area_i u_a,i); its
//    offset from the axis is the centroid's distance to the axis line;
//  - jet angle: the angle between the axis and the core's flow-weighted mean velocity;
//  - core area and its mean axial velocity.
#include <Eigen/Core>
#include <vector>

namespace valvesim::postprocess {

struct PlaneSamples {
  Eigen::Matrix3Xd points;    ///< on the plane
  Eigen::Matrix3Xd velocity;  ///< one vector per point
  std::vector<double> area;   ///< the area each point stands for
};

struct JetMetrics {
  double flow_rate = 0.0;
  double peak_velocity = 0.0;  ///< largest axial velocity
  Eigen::Vector3d peak_at = Eigen::Vector3d::Zero();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double centroid_offset = 0.0;  ///< distance of the centroid to the axis line
  double angle_deg = 0.0;        ///< between the axis and the core's mean velocity
  double core_area = 0.0;
  double core_mean_velocity = 0.0;  ///< area average of u_a over the core
};

/// Jet metrics of the samples; the axis line passes through `axis_point` along `axis`.
/// Throws std::invalid_argument when the sizes differ, there are no samples or no sample
/// has forward (positive axial) flow.
JetMetrics jet_metrics(const PlaneSamples& samples, const Eigen::Vector3d& axis_point,
                       const Eigen::Vector3d& axis);

}  // namespace valvesim::postprocess
