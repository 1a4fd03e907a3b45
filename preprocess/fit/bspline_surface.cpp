#include "preprocess/fit/bspline_surface.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace valvesim::preprocess {

std::vector<double> BSplineSurface::clamped_knots(int count, int degree, double crease) {
  if (degree < 1 || count <= degree) {
    throw std::invalid_argument("BSplineSurface::clamped_knots: needs count > degree >= 1");
  }
  // count + degree + 1 knots: degree + 1 zeros, the interior ones, degree + 1 ones.
  std::vector<double> k(static_cast<std::size_t>(degree + 1), 0.0);
  const int interior = count - degree - 1;
  if (!(crease > 0.0 && crease < 1.0)) {
    for (int i = 0; i < interior; ++i) k.push_back(static_cast<double>(i + 1) / (interior + 1));
  } else {
    // n1 + n2 spans either side: (n1 - 1) + degree + (n2 - 1) interior knots.
    const int spans = interior - degree + 2;
    if (spans < 2) {
      throw std::invalid_argument(
          "BSplineSurface::clamped_knots: a crease needs count >= 2 degree + 1");
    }
    const int n1 = std::clamp(static_cast<int>(std::lround(spans * crease)), 1, spans - 1);
    const int n2 = spans - n1;
    for (int i = 1; i < n1; ++i) k.push_back(crease * i / n1);
    for (int i = 0; i < degree; ++i) k.push_back(crease);
    for (int i = 1; i < n2; ++i) k.push_back(crease + (1.0 - crease) * i / n2);
  }
  k.insert(k.end(), static_cast<std::size_t>(degree + 1), 1.0);
  return k;
}

BSplineSurface::BSplineSurface(int nu, int nv, int p, int q) : nu_(nu), nv_(nv), p_(p), q_(q) {
  if (p < 1 || q < 1 || nu <= p || nv <= q) {
    throw std::invalid_argument("BSplineSurface: needs nu > p >= 1 and nv > q >= 1");
  }
  knots_u_ = clamped_knots(nu, p);
  knots_v_ = clamped_knots(nv, q);
  control_.assign(static_cast<std::size_t>(nu * nv), Eigen::Vector3d::Zero());
}

BSplineSurface::BSplineSurface(std::vector<double> knots_u, int nv, int p, int q)
    : nu_(static_cast<int>(knots_u.size()) - p - 1), nv_(nv), p_(p), q_(q) {
  if (p < 1 || q < 1 || nu_ <= p || nv <= q) {
    throw std::invalid_argument("BSplineSurface: needs nu > p >= 1 and nv > q >= 1");
  }
  bool ok = std::is_sorted(knots_u.begin(), knots_u.end());
  for (int i = 0; i <= p; ++i) {
    ok =
        ok && knots_u[static_cast<std::size_t>(i)] == 0.0 && knots_u[knots_u.size() - 1 - i] == 1.0;
  }
  for (std::size_t i = static_cast<std::size_t>(p) + 1;
       ok && i + static_cast<std::size_t>(p) + 1 < knots_u.size(); ++i) {
    const auto multiplicity = std::count(knots_u.begin(), knots_u.end(), knots_u[i]);
    ok = multiplicity <= p;
  }
  if (!ok) {
    throw std::invalid_argument(
        "BSplineSurface: the u knots must be clamped on [0, 1], non-decreasing, with interior "
        "multiplicity <= p");
  }
  knots_u_ = std::move(knots_u);
  knots_v_ = clamped_knots(nv, q);
  control_.assign(static_cast<std::size_t>(nu_ * nv), Eigen::Vector3d::Zero());
}

int BSplineSurface::basis(const std::vector<double>& knots, int degree, int count, double t,
                          std::vector<double>& values, std::vector<double>* ders) {
  t = std::clamp(t, 0.0, 1.0);
  // The knot span: knots[span] <= t < knots[span + 1], the last span closed.
  int span = count - 1;
  if (t < knots[static_cast<std::size_t>(count)]) {
    span = static_cast<int>(std::upper_bound(knots.begin() + degree, knots.begin() + count + 1, t) -
                            knots.begin()) -
           1;
  }
  // Cox-de Boor, keeping the degree - 1 functions for the derivative (The NURBS Book A2.2).
  std::vector<double> left(static_cast<std::size_t>(degree + 1)),
      right(static_cast<std::size_t>(degree + 1));
  std::vector<std::vector<double>> n(static_cast<std::size_t>(degree + 1));
  n[0] = {1.0};
  for (int j = 1; j <= degree; ++j) {
    left[static_cast<std::size_t>(j)] = t - knots[static_cast<std::size_t>(span + 1 - j)];
    right[static_cast<std::size_t>(j)] = knots[static_cast<std::size_t>(span + j)] - t;
    n[static_cast<std::size_t>(j)].assign(static_cast<std::size_t>(j + 1), 0.0);
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      const double denom =
          right[static_cast<std::size_t>(r + 1)] + left[static_cast<std::size_t>(j - r)];
      const double temp =
          denom > 0.0 ? n[static_cast<std::size_t>(j - 1)][static_cast<std::size_t>(r)] / denom
                      : 0.0;
      n[static_cast<std::size_t>(j)][static_cast<std::size_t>(r)] =
          saved + right[static_cast<std::size_t>(r + 1)] * temp;
      saved = left[static_cast<std::size_t>(j - r)] * temp;
    }
    n[static_cast<std::size_t>(j)][static_cast<std::size_t>(j)] = saved;
  }
  values = n[static_cast<std::size_t>(degree)];
  if (ders != nullptr) {
    // N'_{i,p} = p (N_{i,p-1} / (k_{i+p} - k_i) - N_{i+1,p-1} / (k_{i+p+1} - k_{i+1})).
    ders->assign(static_cast<std::size_t>(degree + 1), 0.0);
    const auto& lower = n[static_cast<std::size_t>(degree - 1)];  // functions span-p+1..span
    for (int r = 0; r <= degree; ++r) {
      const int i = span - degree + r;
      double d = 0.0;
      if (r >= 1) {
        const double den =
            knots[static_cast<std::size_t>(i + degree)] - knots[static_cast<std::size_t>(i)];
        if (den > 0.0) d += lower[static_cast<std::size_t>(r - 1)] / den;
      }
      if (r <= degree - 1) {
        const double den = knots[static_cast<std::size_t>(i + degree + 1)] -
                           knots[static_cast<std::size_t>(i + 1)];
        if (den > 0.0) d -= lower[static_cast<std::size_t>(r)] / den;
      }
      (*ders)[static_cast<std::size_t>(r)] = degree * d;
    }
  }
  return span - degree;
}

Eigen::Vector3d BSplineSurface::point(double u, double v) const {
  std::vector<double> bu, bv;
  const int iu = basis(knots_u_, p_, nu_, u, bu);
  const int iv = basis(knots_v_, q_, nv_, v, bv);
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (int b = 0; b <= q_; ++b) {
    for (int a = 0; a <= p_; ++a) {
      s += bu[static_cast<std::size_t>(a)] * bv[static_cast<std::size_t>(b)] *
           control(iu + a, iv + b);
    }
  }
  return s;
}

void BSplineSurface::derivatives(double u, double v, Eigen::Vector3d& s, Eigen::Vector3d& su,
                                 Eigen::Vector3d& sv) const {
  std::vector<double> bu, bv, du, dv;
  const int iu = basis(knots_u_, p_, nu_, u, bu, &du);
  const int iv = basis(knots_v_, q_, nv_, v, bv, &dv);
  s.setZero();
  su.setZero();
  sv.setZero();
  for (int b = 0; b <= q_; ++b) {
    for (int a = 0; a <= p_; ++a) {
      const Eigen::Vector3d& c = control(iu + a, iv + b);
      const auto ia = static_cast<std::size_t>(a), ib = static_cast<std::size_t>(b);
      s += bu[ia] * bv[ib] * c;
      su += du[ia] * bv[ib] * c;
      sv += bu[ia] * dv[ib] * c;
    }
  }
}

Eigen::Vector2d BSplineSurface::closest(const Eigen::Vector3d& x, Eigen::Vector2d uv) const {
  for (int it = 0; it < 8; ++it) {
    Eigen::Vector3d p, su, sv;
    derivatives(uv.x(), uv.y(), p, su, sv);
    Eigen::Matrix<double, 3, 2> j;
    j << su, sv;
    Eigen::Matrix2d n = j.transpose() * j;
    n.diagonal().array() += 1e-9 * (n.trace() + 1e-12);
    const Eigen::Vector2d step = -n.ldlt().solve(j.transpose() * (p - x));
    uv = (uv + step).cwiseMax(0.0).cwiseMin(1.0);
    if (step.norm() < 1e-10) break;
  }
  return uv;
}

}  // namespace valvesim::preprocess
