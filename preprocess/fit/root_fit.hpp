#pragma once
// valvesim::preprocess — the root lumen as a tubular B-spline surface fitted to its cleaned
// points (issue 6), in the valve frame (mm).
//
// About the valve axis the lumen is star-shaped (every ray from the axis meets it once), so
// it is the radius function r(theta, z): a cubic tensor-product B-spline, periodic in theta
// (uniform knots, `control_theta` coefficients around) and clamped in z over the height
// range the points cover densely (0.5 mm slices with at least a quarter of the median
// slice's points; points beyond are left out) (`control_z` coefficients), fitted by
// regularised least squares
//     sum_k (r(theta_k, z_k) - r_k)^2 + lambda N sum |second differences of the coefficients|^2,
// the second differences around, along, and scaled to the coefficients' spacing. Surface
// point: (r cos theta, r sin theta, z).
#include <Eigen/Core>
#include <vector>

#include "common/mesh/surface_mesh.hpp"

namespace valvesim::preprocess {

struct RootFitParameters {
  int control_theta = 48;  ///< coefficients around (periodic)
  int control_z = 24;      ///< coefficients along the axis
  double smoothing = 1e-4;
};

class RootSurfaceFit {
 public:
  /// Fits to `points` (valve frame). Throws Error when there are too few points or they
  /// span under 5 mm along the axis.
  RootSurfaceFit(const Eigen::Matrix3Xd& points, const RootFitParameters& parameters = {});

  double radius(double theta, double z) const;
  Eigen::Vector3d point(double theta, double z) const;
  double z_min() const { return z_min_; }
  double z_max() const { return z_max_; }
  /// The coefficients (control_theta x control_z): on span k = floor(n theta / 2 pi) around,
  /// r uses coefficients k .. k + 3 (mod n) with the uniform cubic B-spline functions of
  /// the span's local coordinate; along, the clamped cubic basis of knots_z() over
  /// t = (z - z_min) / (z_max - z_min).
  const Eigen::MatrixXd& coefficients() const { return coefficients_; }
  const std::vector<double>& knots_z() const { return knots_z_; }
  double rms_residual() const { return rms_; }
  double max_residual() const { return max_; }

  /// Triangulated on n_theta x n_z points (an open tube), mapped by `to_patient`.
  template <class Map>
  mesh::SurfaceMesh triangulate(int n_theta, int n_z, const Map& to_patient) const;

 private:
  void basis(double theta, double z, int& i0, int& j0, double bu[4], double bv[4]) const;

  RootFitParameters p_;
  double z_min_ = 0.0, z_max_ = 1.0;
  std::vector<double> knots_z_;
  Eigen::MatrixXd coefficients_;  ///< control_theta x control_z
  double rms_ = 0.0, max_ = 0.0;
};

template <class Map>
mesh::SurfaceMesh RootSurfaceFit::triangulate(int n_theta, int n_z, const Map& to_patient) const {
  mesh::SurfaceMesh out;
  out.points.resize(3, static_cast<Eigen::Index>(n_theta) * (n_z + 1));
  auto id = [&](int i, int j) { return static_cast<std::int32_t>(j * n_theta + (i % n_theta)); };
  for (int j = 0; j <= n_z; ++j) {
    const double z = z_min_ + (z_max_ - z_min_) * j / n_z;
    for (int i = 0; i < n_theta; ++i) {
      out.points.col(id(i, j)) = to_patient(point(2.0 * 3.14159265358979323846 * i / n_theta, z));
    }
  }
  for (int j = 0; j < n_z; ++j) {
    for (int i = 0; i < n_theta; ++i) {
      out.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      out.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  out.source = "fitted root lumen";
  return out;
}

}  // namespace valvesim::preprocess
