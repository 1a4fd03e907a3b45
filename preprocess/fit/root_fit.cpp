#include "preprocess/fit/root_fit.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <numbers>

#include "common/core/error.hpp"
#include "preprocess/fit/bspline_surface.hpp"

namespace valvesim::preprocess {

namespace {

constexpr double kPi = std::numbers::pi;

// Uniform cubic B-spline basis on [0, 1) for the local coordinate s of a knot span.
void uniform_cubic(double s, double b[4]) {
  const double t = 1.0 - s;
  b[0] = t * t * t / 6.0;
  b[1] = (3 * s * s * s - 6 * s * s + 4) / 6.0;
  b[2] = (-3 * s * s * s + 3 * s * s + 3 * s + 1) / 6.0;
  b[3] = s * s * s / 6.0;
}

// The height range the root's points cover densely: 0.5 mm slices, from the lowest to the
// highest slice holding at least a quarter of the median slice's points (a few stray points
// beyond the cloud's ends would otherwise stretch the range, leaving the fit's clamped
// ends on almost no data); the points within it.
Eigen::Matrix3Xd within_height_range(const Eigen::Matrix3Xd& points, double& z_min, double& z_max) {
  if (points.cols() == 0) {
    z_min = z_max = 0.0;
    return points;
  }
  const double lo = points.row(2).minCoeff(), hi = points.row(2).maxCoeff();
  constexpr double kSlice = 0.5;
  const int n = std::max(1, static_cast<int>(std::ceil((hi - lo) / kSlice)));
  std::vector<int> count(static_cast<std::size_t>(n), 0);
  for (Eigen::Index k = 0; k < points.cols(); ++k) {
    ++count[static_cast<std::size_t>(
        std::min(n - 1, static_cast<int>((points(2, k) - lo) / kSlice)))];
  }
  std::vector<int> sorted = count;
  std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
  const int threshold = std::max(1, sorted[static_cast<std::size_t>(n / 2)] / 4);
  int first = 0, last = n - 1;
  while (first < n - 1 && count[static_cast<std::size_t>(first)] < threshold) ++first;
  while (last > first && count[static_cast<std::size_t>(last)] < threshold) --last;
  z_min = first == 0 ? lo : lo + kSlice * first;
  z_max = last == n - 1 ? hi : lo + kSlice * (last + 1);
  std::vector<Eigen::Index> keep;
  for (Eigen::Index k = 0; k < points.cols(); ++k) {
    if (points(2, k) >= z_min && points(2, k) <= z_max) keep.push_back(k);
  }
  Eigen::Matrix3Xd out(3, static_cast<Eigen::Index>(keep.size()));
  for (std::size_t i = 0; i < keep.size(); ++i)
    out.col(static_cast<Eigen::Index>(i)) = points.col(keep[i]);
  return out;
}

}  // namespace

void RootSurfaceFit::basis(double theta, double z, int& i0, int& j0, double bu[4],
                           double bv[4]) const {
  // Around: periodic, span k covers [k, k + 1) / n of the turn; coefficients k .. k + 3
  // (mod n) with the span's own functions.
  const int n = p_.control_theta;
  double x = theta / (2 * kPi);
  x -= std::floor(x);
  const double span = x * n;
  const int k = std::min(static_cast<int>(span), n - 1);
  uniform_cubic(span - k, bu);
  i0 = k;
  // Along: clamped.
  std::vector<double> values;
  const double t = (z - z_min_) / (z_max_ - z_min_);
  j0 = BSplineSurface::basis(knots_z_, 3, p_.control_z, t, values);
  for (int a = 0; a < 4; ++a) bv[a] = values[static_cast<std::size_t>(a)];
}

RootSurfaceFit::RootSurfaceFit(const Eigen::Matrix3Xd& all_points, const RootFitParameters& p)
    : p_(p) {
  const Eigen::Matrix3Xd points = within_height_range(all_points, z_min_, z_max_);
  const int nt = p.control_theta, nz = p.control_z;
  if (all_points.cols() < 4 * nt * nz / 3 || points.cols() < 4 * nt * nz / 3) {
    ErrorContext where;
    where.field = "root";
    throw Error("has " + std::to_string(points.cols()) + " points, too few for the lumen fit",
                where, "give the root lumen's points (thousands at 0.5 mm spacing)");
  }
  if (!(z_max_ - z_min_ > 5.0)) {
    ErrorContext where;
    where.field = "root";
    throw Error("spans under 5 mm along the valve axis", where,
                "give the root from the outflow tract to the ascending aorta");
  }
  BSplineSurface shape(4, nz);  // only for its clamped knots along z
  knots_z_ = shape.knots_v();
  const int m = nt * nz;
  auto index = [&](int i, int j) { return ((i % nt + nt) % nt) + nt * j; };
  Eigen::MatrixXd ata = Eigen::MatrixXd::Zero(m, m);
  Eigen::VectorXd atb = Eigen::VectorXd::Zero(m);
  std::vector<double> theta(static_cast<std::size_t>(points.cols())),
      radius(static_cast<std::size_t>(points.cols()));
  for (Eigen::Index k = 0; k < points.cols(); ++k) {
    theta[static_cast<std::size_t>(k)] = std::atan2(points(1, k), points(0, k));
    radius[static_cast<std::size_t>(k)] = points.col(k).head<2>().norm();
    int i0 = 0, j0 = 0;
    double bu[4], bv[4];
    basis(theta[static_cast<std::size_t>(k)], points(2, k), i0, j0, bu, bv);
    int idx[16];
    double w[16];
    for (int b = 0; b < 4; ++b) {
      for (int a = 0; a < 4; ++a) {
        idx[a + 4 * b] = index(i0 + a, j0 + b);
        w[a + 4 * b] = bu[a] * bv[b];
      }
    }
    for (int r = 0; r < 16; ++r) {
      atb(idx[r]) += w[r] * radius[static_cast<std::size_t>(k)];
      for (int c = 0; c < 16; ++c) ata(idx[r], idx[c]) += w[r] * w[c];
    }
  }
  // Second differences around (periodic) and along, each scaled to its spacing in mm so
  // that both directions are smoothed alike.
  const double lambda = p.smoothing * static_cast<double>(points.cols());
  const double mean_radius =
      Eigen::Map<const Eigen::VectorXd>(radius.data(), static_cast<Eigen::Index>(radius.size()))
          .mean();
  const double h_theta = 2 * kPi * mean_radius / nt, h_z = (z_max_ - z_min_) / (nz - 3);
  auto stencil = [&](int a, int b, int c, double scale) {
    const int idx[3] = {a, b, c};
    const double w[3] = {1.0, -2.0, 1.0};
    for (int r = 0; r < 3; ++r) {
      for (int q = 0; q < 3; ++q) ata(idx[r], idx[q]) += lambda * scale * w[r] * w[q];
    }
  };
  for (int j = 0; j < nz; ++j) {
    for (int i = 0; i < nt; ++i) {
      stencil(index(i - 1, j), index(i, j), index(i + 1, j), std::pow(h_z / h_theta, 2));
      if (j >= 1 && j + 1 < nz) stencil(index(i, j - 1), index(i, j), index(i, j + 1), 1.0);
    }
  }
  ata.diagonal().array() += 1e-10 * (ata.diagonal().maxCoeff() + 1.0);
  const Eigen::VectorXd c = ata.ldlt().solve(atb);
  coefficients_.resize(nt, nz);
  for (int j = 0; j < nz; ++j) {
    for (int i = 0; i < nt; ++i) coefficients_(i, j) = c(index(i, j));
  }
  double sum = 0.0;
  for (Eigen::Index k = 0; k < points.cols(); ++k) {
    // The radial misfit, close to the normal distance where the wall is steep only slightly.
    const double d = std::abs(this->radius(theta[static_cast<std::size_t>(k)], points(2, k)) -
                              radius[static_cast<std::size_t>(k)]);
    sum += d * d;
    max_ = std::max(max_, d);
  }
  rms_ = std::sqrt(sum / static_cast<double>(points.cols()));
}

double RootSurfaceFit::radius(double theta, double z) const {
  int i0 = 0, j0 = 0;
  double bu[4], bv[4];
  basis(theta, z, i0, j0, bu, bv);
  const int nt = p_.control_theta;
  double r = 0.0;
  for (int b = 0; b < 4; ++b) {
    for (int a = 0; a < 4; ++a) r += bu[a] * bv[b] * coefficients_((i0 + a) % nt, j0 + b);
  }
  return r;
}

Eigen::Vector3d RootSurfaceFit::point(double theta, double z) const {
  const double r = radius(theta, z);
  return {r * std::cos(theta), r * std::sin(theta), z};
}

}  // namespace valvesim::preprocess
