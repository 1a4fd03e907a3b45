#include "postprocess/metrics/orifice.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace valvesim::postprocess {

double signed_area(const std::vector<Eigen::Vector2d>& p) {
  double twice = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d& a = p[i];
    const Eigen::Vector2d& b = p[(i + 1) % p.size()];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * twice;
}

double EquivalentEllipse::eccentricity() const {
  if (!(major > 0.0)) return 0.0;
  const double r = minor / major;
  return std::sqrt(std::max(0.0, 1.0 - r * r));
}

EquivalentEllipse equivalent_ellipse(const std::vector<Eigen::Vector2d>& p) {
  if (p.size() < 3) {
    throw std::invalid_argument("equivalent_ellipse: a polygon needs three or more vertices");
  }
  // Area moments by Green's theorem, about the first vertex (better conditioned far from
  // the origin): A, the first moments and the second moments of the polygon.
  const Eigen::Vector2d o = p.front();
  double a = 0.0, sx = 0.0, sy = 0.0, sxx = 0.0, syy = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d u = p[i] - o, v = p[(i + 1) % p.size()] - o;
    const double c = u.x() * v.y() - v.x() * u.y();
    a += c;
    sx += (u.x() + v.x()) * c;
    sy += (u.y() + v.y()) * c;
    sxx += (u.x() * u.x() + u.x() * v.x() + v.x() * v.x()) * c;
    syy += (u.y() * u.y() + u.y() * v.y() + v.y() * v.y()) * c;
    sxy += (u.x() * v.y() + 2.0 * u.x() * u.y() + 2.0 * v.x() * v.y() + v.x() * u.y()) * c;
  }
  a *= 0.5;
  if (!(std::abs(a) > 0.0)) {
    throw std::invalid_argument("equivalent_ellipse: the polygon has no area");
  }
  // Orientation-independent: a clockwise polygon has all moments negated.
  const double sign = a > 0.0 ? 1.0 : -1.0;
  a *= sign;
  const Eigen::Vector2d centroid(sign * sx / (6.0 * a), sign * sy / (6.0 * a));
  Eigen::Matrix2d m;
  m(0, 0) = sign * sxx / 12.0 - a * centroid.x() * centroid.x();
  m(1, 1) = sign * syy / 12.0 - a * centroid.y() * centroid.y();
  m(0, 1) = m(1, 0) = sign * sxy / 24.0 - a * centroid.x() * centroid.y();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(m);  // ascending
  EquivalentEllipse e;
  e.area = a;
  e.centre = o + centroid;
  e.major = 2.0 * std::sqrt(std::max(0.0, eig.eigenvalues()(1)) / a);
  e.minor = 2.0 * std::sqrt(std::max(0.0, eig.eigenvalues()(0)) / a);
  e.major_direction = eig.eigenvectors().col(1);
  return e;
}

double major_axis_angle(const EquivalentEllipse& e, const Eigen::Vector3d& axis,
                        const Eigen::Vector3d& x_axis) {
  const Eigen::Vector3d n = axis.normalized();
  const Eigen::Vector3d e1 = n.unitOrthogonal();  // orifice_loop's basis of the plane
  const Eigen::Vector3d e2 = n.cross(e1);
  const Eigen::Vector3d m = e.major_direction[0] * e1 + e.major_direction[1] * e2;
  const Eigen::Vector3d x = (x_axis - x_axis.dot(n) * n).normalized();
  const double deg = std::atan2(m.dot(n.cross(x)), m.dot(x)) * 180.0 / std::numbers::pi;
  return std::fmod(std::fmod(deg, 180.0) + 180.0, 180.0);
}

std::vector<Eigen::Vector2d> orifice_loop(const std::vector<Eigen::Matrix3Xd>& free_edges,
                                          const Eigen::Vector3d& origin,
                                          const Eigen::Vector3d& axis) {
  const Eigen::Vector3d n = axis.normalized();
  const Eigen::Vector3d e1 = n.unitOrthogonal();
  const Eigen::Vector3d e2 = n.cross(e1);
  std::vector<Eigen::Vector2d> loop;
  for (const Eigen::Matrix3Xd& edge : free_edges) {
    for (Eigen::Index i = 0; i < edge.cols(); ++i) {
      const Eigen::Vector3d d = edge.col(i) - origin;
      const Eigen::Vector2d q(d.dot(e1), d.dot(e2));
      // A commissure ends one free edge and starts the next: keep it once.
      if (!loop.empty() && (loop.back() - q).norm() <= 1e-12 * (1.0 + q.norm())) continue;
      loop.push_back(q);
    }
  }
  if (loop.size() > 1 &&
      (loop.back() - loop.front()).norm() <= 1e-12 * (1.0 + loop.front().norm())) {
    loop.pop_back();
  }
  return loop;
}

double geometric_orifice_area(const std::vector<Eigen::Matrix3Xd>& free_edges,
                              const Eigen::Vector3d& origin, const Eigen::Vector3d& axis) {
  return std::abs(signed_area(orifice_loop(free_edges, origin, axis)));
}

}  // namespace valvesim::postprocess
