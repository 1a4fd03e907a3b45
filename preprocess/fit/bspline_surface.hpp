#pragma once
// valvesim::preprocess::BSplineSurface — a tensor-product B-spline surface
//     S(u, v) = sum_i sum_j N_i,p(u) N_j,q(v) P_ij,   u, v in [0, 1],
// with clamped knot vectors (the surface interpolates its corner control points and its
// boundary follows the boundary control polygons; uniform unless given, e.g. with a crease:
// an interior u knot of multiplicity p, where the surface is only C0), evaluated with the Cox-de
// Boor recursion (Piegl & Tiller, The NURBS Book, 2nd ed., algorithms A2.1-A2.3). A NURBS with all
// weights 1; written to STEP through gmsh's OpenCASCADE kernel later.
#include <Eigen/Core>
#include <limits>
#include <vector>

namespace valvesim::preprocess {

class BSplineSurface {
 public:
  /// nu x nv control points (nu > p, nv > q), all at the origin.
  BSplineSurface(int nu, int nv, int p = 3, int q = 3);
  /// Control points at the origin for the u knots given (clamped: p + 1 zeros and ones at
  /// the ends, non-decreasing, interior multiplicity <= p; nu = knots_u.size() - p - 1) and
  /// nv clamped uniform in v. Throws std::invalid_argument otherwise.
  BSplineSurface(std::vector<double> knots_u, int nv, int p = 3, int q = 3);

  /// Clamped knots in [0, 1] for `count` control points of `degree`: uniform, or, with
  /// `crease` in (0, 1), uniform on either side of a knot of multiplicity `degree` at
  /// `crease` (the spans shared in proportion to the two sides' lengths).
  static std::vector<double> clamped_knots(
      int count, int degree, double crease = std::numeric_limits<double>::quiet_NaN());

  int nu() const { return nu_; }
  int nv() const { return nv_; }
  int degree_u() const { return p_; }
  int degree_v() const { return q_; }
  const std::vector<double>& knots_u() const { return knots_u_; }
  const std::vector<double>& knots_v() const { return knots_v_; }

  /// Control point (i, j), i < nu, j < nv.
  Eigen::Vector3d& control(int i, int j) { return control_[static_cast<std::size_t>(i + nu_ * j)]; }
  const Eigen::Vector3d& control(int i, int j) const {
    return control_[static_cast<std::size_t>(i + nu_ * j)];
  }

  Eigen::Vector3d point(double u, double v) const;
  /// Point and first derivatives.
  void derivatives(double u, double v, Eigen::Vector3d& s, Eigen::Vector3d& su,
                   Eigen::Vector3d& sv) const;

  /// Parameters of the point of the surface closest to x, by Gauss-Newton from `start`
  /// (kept in [0, 1]^2; a local search: start near the answer).
  Eigen::Vector2d closest(const Eigen::Vector3d& x, Eigen::Vector2d start) const;

  /// The nonzero basis functions at u: first index and p + 1 values (and their
  /// derivatives when `ders` is given).
  static int basis(const std::vector<double>& knots, int degree, int count, double t,
                   std::vector<double>& values, std::vector<double>* ders = nullptr);

 private:
  int nu_, nv_, p_, q_;
  std::vector<double> knots_u_, knots_v_;
  std::vector<Eigen::Vector3d> control_;
};

}  // namespace valvesim::preprocess
