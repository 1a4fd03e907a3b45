#include "preprocess/fit/leaflet_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <optional>

#include "common/core/error.hpp"

namespace valvesim::preprocess {

namespace {

constexpr double kPi = std::numbers::pi;

// The leaflet's boundary curves in top view: attachment line A(u) and free edge F(u).
class TopView {
 public:
  TopView(const std::vector<AttachmentSample>& attachment, const Eigen::Vector3d& c1,
          const Eigen::Vector3d& c2, const Eigen::Vector2d& coaptation)
      : c1_(c1.head<2>()), c2_(c2.head<2>()), p_(coaptation) {
    // Unwrapped angles: the samples increase; the commissures bracket them.
    double previous = attachment.empty() ? std::atan2(c1.y(), c1.x()) : attachment.front().theta;
    for (const auto& s : attachment) {
      double t = s.theta;
      while (t < previous - kPi) t += 2 * kPi;
      while (t > previous + kPi) t -= 2 * kPi;
      theta_.push_back(t);
      radius_.push_back(s.radius);
      previous = t;
    }
    // The commissures' angles, each unwrapped to the nearest of the line's ends (a sample
    // may lie a little beyond a commissure's angle); samples outside them are dropped.
    theta1_ = std::atan2(c1.y(), c1.x());
    theta2_ = std::atan2(c2.y(), c2.x());
    if (!theta_.empty()) {
      while (theta1_ > theta_.front() + kPi) theta1_ -= 2 * kPi;
      while (theta1_ < theta_.front() - kPi) theta1_ += 2 * kPi;
      while (theta2_ > theta_.back() + kPi) theta2_ -= 2 * kPi;
      while (theta2_ < theta_.back() - kPi) theta2_ += 2 * kPi;
    }
    while (theta2_ <= theta1_) theta2_ += 2 * kPi;
    std::vector<double> kept_theta, kept_radius;
    for (std::size_t i = 0; i < theta_.size(); ++i) {
      if (theta_[i] > theta1_ && theta_[i] < theta2_) {
        kept_theta.push_back(theta_[i]);
        kept_radius.push_back(radius_[i]);
      }
    }
    theta_ = std::move(kept_theta);
    radius_ = std::move(kept_radius);
    theta_.insert(theta_.begin(), theta1_);
    radius_.insert(radius_.begin(), c1_.norm());
    theta_.push_back(theta2_);
    radius_.push_back(c2_.norm());
    l1_ = (p_ - c1_).norm();
    l2_ = (c2_ - p_).norm();
  }

  Eigen::Vector2d attachment(double u) const {
    const double t = theta1_ + std::clamp(u, 0.0, 1.0) * (theta2_ - theta1_);
    const auto it = std::upper_bound(theta_.begin(), theta_.end(), t);
    const std::size_t k = std::clamp<std::size_t>(static_cast<std::size_t>(it - theta_.begin()), 1,
                                                  theta_.size() - 1);
    const double w = (t - theta_[k - 1]) / std::max(theta_[k] - theta_[k - 1], 1e-12);
    const double r = (1 - w) * radius_[k - 1] + w * radius_[k];
    return {r * std::cos(t), r * std::sin(t)};
  }
  Eigen::Vector2d free_edge(double u) const {
    const double l = std::clamp(u, 0.0, 1.0) * (l1_ + l2_);
    if (l <= l1_) return c1_ + (l1_ > 0 ? l / l1_ : 0.0) * (p_ - c1_);
    return p_ + (l2_ > 0 ? (l - l1_) / l2_ : 1.0) * (c2_ - p_);
  }
  Eigen::Vector2d map(double u, double v) const {
    return (1.0 - v) * attachment(u) + v * free_edge(u);
  }
  /// u of an attachment sample's angle (unwrapped next to the leaflet's range).
  double u_of(double theta) const {
    const double mid = 0.5 * (theta1_ + theta2_);
    while (theta < mid - kPi) theta += 2 * kPi;
    while (theta > mid + kPi) theta -= 2 * kPi;
    return (theta - theta1_) / (theta2_ - theta1_);
  }

 private:
  Eigen::Vector2d c1_, c2_, p_;
  std::vector<double> theta_, radius_;
  double theta1_ = 0.0, theta2_ = 0.0, l1_ = 0.0, l2_ = 0.0;
};

// (u, v) of a top-view point: the nearest node of a grid of the map, then Newton.
std::vector<Eigen::Vector2d> initial_parameters(const Eigen::Matrix3Xd& points,
                                                const TopView& top) {
  const int gu = 160, gv = 60;
  std::vector<Eigen::Vector2d> nodes, params;
  for (int j = 0; j <= gv; ++j) {
    for (int i = 0; i <= gu; ++i) {
      const Eigen::Vector2d uv(static_cast<double>(i) / gu, static_cast<double>(j) / gv);
      params.push_back(uv);
      nodes.push_back(top.map(uv.x(), uv.y()));
    }
  }
  std::vector<Eigen::Vector2d> out;
  out.reserve(static_cast<std::size_t>(points.cols()));
  for (Eigen::Index k = 0; k < points.cols(); ++k) {
    const Eigen::Vector2d p = points.col(k).head<2>();
    std::size_t best = 0;
    double best_d = 1e300;
    for (std::size_t n = 0; n < nodes.size(); ++n) {
      const double d = (nodes[n] - p).squaredNorm();
      if (d < best_d) {
        best_d = d;
        best = n;
      }
    }
    Eigen::Vector2d uv = params[best];
    for (int it = 0; it < 6; ++it) {
      const double h = 1e-5;
      const Eigen::Vector2d f = top.map(uv.x(), uv.y()) - p;
      Eigen::Matrix2d j;
      j.col(0) = (top.map(uv.x() + h, uv.y()) - top.map(uv.x() - h, uv.y())) / (2 * h);
      j.col(1) = (top.map(uv.x(), uv.y() + h) - top.map(uv.x(), uv.y() - h)) / (2 * h);
      if (std::abs(j.determinant()) < 1e-12) break;
      uv -= j.inverse() * f;
      uv = uv.cwiseMax(0.0).cwiseMin(1.0);
    }
    out.push_back(uv);
  }
  return out;
}

// Unknowns: the interior control points (i = 1 .. nu-2, all j), then the two collapsed
// columns (u = 0, u = 1), each one point.
struct Unknowns {
  int nu, nv;
  int count() const { return (nu - 2) * nv + 2; }
  int index(int i, int j) const {
    if (i == 0) return count() - 2;
    if (i == nu - 1) return count() - 1;
    return (i - 1) + (nu - 2) * j;
  }
};

// Boundary conditions of the fit, as penalties: the attachment line (v = 0) on the wall
// where the valve frame found it, the free edge (v = 1) in top view on the coaptation
// lines, the collapsed columns at the commissures. Without them noise spreads the points'
// outline, and the patch with it, by about sigma all round (+10 % area at 0.3 mm).
struct Boundary {
  std::vector<std::pair<double, Eigen::Vector3d>> attachment;  // (u, point)
  std::vector<std::pair<double, Eigen::Vector2d>> free_edge;   // (u, top-view point)
  std::vector<std::pair<double, double>> free_edge_height;     // (u, z), from the points
  Eigen::Vector3d c1, c2;
  // A conjoint cusp's vestigial commissure: its point on the attachment line (u, point),
  // and the control-point column of the crease (C0 along u there), -1 when none.
  std::optional<std::pair<double, Eigen::Vector3d>> fused_commissure;
  int crease_column = -1;
};

void fit_control_points(BSplineSurface& s, const Eigen::Matrix3Xd& points,
                        const std::vector<Eigen::Vector2d>& uv, double smoothing,
                        const Boundary& boundary) {
  const Unknowns x{s.nu(), s.nv()};
  const int m = x.count();
  Eigen::MatrixXd ata = Eigen::MatrixXd::Zero(m, m);
  Eigen::MatrixXd atb = Eigen::MatrixXd::Zero(m, 3);
  std::vector<double> bu, bv;
  std::vector<std::pair<int, double>> row;
  auto basis_row = [&](double u, double v) {
    const int iu = BSplineSurface::basis(s.knots_u(), s.degree_u(), s.nu(), u, bu);
    const int iv = BSplineSurface::basis(s.knots_v(), s.degree_v(), s.nv(), v, bv);
    row.clear();
    for (int b = 0; b <= s.degree_v(); ++b) {
      for (int a = 0; a <= s.degree_u(); ++a) {
        row.emplace_back(x.index(iu + a, iv + b),
                         bu[static_cast<std::size_t>(a)] * bv[static_cast<std::size_t>(b)]);
      }
    }
  };
  auto add_row = [&](Eigen::MatrixXd& normal, Eigen::MatrixXd& rhs, double weight,
                     const Eigen::RowVectorXd& target) {
    for (const auto& [r, wr] : row) {
      rhs.row(r) += weight * wr * target;
      for (const auto& [c, wc] : row) normal(r, c) += weight * wr * wc;
    }
  };
  for (Eigen::Index k = 0; k < points.cols(); ++k) {
    basis_row(uv[static_cast<std::size_t>(k)].x(), uv[static_cast<std::size_t>(k)].y());
    add_row(ata, atb, 1.0, points.col(k).transpose());
  }
  const double n = static_cast<double>(points.cols());
  // The attachment line, all three coordinates: together as strong as a fifth of the points.
  if (!boundary.attachment.empty()) {
    const double w = 0.2 * n / static_cast<double>(boundary.attachment.size());
    for (const auto& [u, a] : boundary.attachment) {
      basis_row(u, 0.0);
      add_row(ata, atb, w, a.transpose());
    }
  }
  // Smoothing: second differences of the control net along u and along v.
  const double lambda = smoothing * n;
  auto add_stencil = [&](int a, int b, int c) {
    const int idx[3] = {a, b, c};
    const double w[3] = {1.0, -2.0, 1.0};
    for (int p = 0; p < 3; ++p) {
      for (int q = 0; q < 3; ++q) ata(idx[p], idx[q]) += lambda * w[p] * w[q];
    }
  };
  for (int j = 0; j < s.nv(); ++j) {
    for (int i = 1; i + 1 < s.nu(); ++i) {
      // The crease may kink in the lower half of the leaflet (the attachment line's V);
      // toward the free edge it fades (a kink there follows the noise).
      if (i == boundary.crease_column && 2 * j < s.nv()) continue;
      add_stencil(x.index(i - 1, j), x.index(i, j), x.index(i + 1, j));
    }
  }
  for (int i = 1; i + 1 < s.nu(); ++i) {
    for (int j = 1; j + 1 < s.nv(); ++j)
      add_stencil(x.index(i, j - 1), x.index(i, j), x.index(i, j + 1));
  }
  // The collapsed columns at the commissures (few points lie near a commissure, none in a
  // missing patch there): as strong as a tenth of the points each.
  const double corner = 0.1 * n;
  // The vestigial commissure's tip, as strong as the commissures.
  if (boundary.fused_commissure) {
    basis_row(boundary.fused_commissure->first, 0.0);
    add_row(ata, atb, corner, boundary.fused_commissure->second.transpose());
  }
  ata(m - 2, m - 2) += corner;
  atb.row(m - 2) += corner * boundary.c1.transpose();
  ata(m - 1, m - 1) += corner;
  atb.row(m - 1) += corner * boundary.c2.transpose();
  // x and y also get the free edge in top view; z does not.
  Eigen::MatrixXd ata_xy = ata, atb_xy = atb;
  if (!boundary.free_edge.empty()) {
    const double w = 0.2 * n / static_cast<double>(boundary.free_edge.size());
    for (const auto& [u, f] : boundary.free_edge) {
      basis_row(u, 1.0);
      Eigen::RowVector3d target(f.x(), f.y(), 0.0);
      add_row(ata_xy, atb_xy, w, target);
    }
  }
  // z gets the free edge's height where the points end (the closed free edge rises nearly
  // vertically along the coaptation surface, where nothing else holds the patch's edge).
  if (!boundary.free_edge_height.empty()) {
    const double w = 0.2 * n / static_cast<double>(boundary.free_edge_height.size());
    for (const auto& [u, z] : boundary.free_edge_height) {
      basis_row(u, 1.0);
      add_row(ata, atb, w, Eigen::RowVector3d(0.0, 0.0, z));
    }
  }
  ata.diagonal().array() += 1e-10 * (ata.diagonal().maxCoeff() + 1.0);
  ata_xy.diagonal().array() += 1e-10 * (ata_xy.diagonal().maxCoeff() + 1.0);
  const Eigen::MatrixXd solution_z = ata.ldlt().solve(atb);
  const Eigen::MatrixXd solution_xy = ata_xy.ldlt().solve(atb_xy);
  for (int j = 0; j < s.nv(); ++j) {
    for (int i = 0; i < s.nu(); ++i) {
      const int r = x.index(i, j);
      s.control(i, j) = Eigen::Vector3d(solution_xy(r, 0), solution_xy(r, 1), solution_z(r, 2));
    }
  }
}

// Where the points end along the free edge: for u = 1/40 .. 39/40, the mean height of the
// two highest points with |u_k - u| < 0.025 among those of v_k > 0.8 (the highest alone
// sits on the noise's upper tail, the mean of three already below the edge). Bands that do
// not reach the free edge (no point beyond v = 0.95) or hold under half the median band's
// points (a missing patch: their top is not the edge) get no target.
std::vector<std::pair<double, double>> free_edge_heights(const Eigen::Matrix3Xd& points,
                                                         const std::vector<Eigen::Vector2d>& uv,
                                                         double z_start, double z_end) {
  struct Band {
    double u;
    std::vector<double> z;
    double v_max = 0.0;
  };
  std::vector<Band> bands;
  for (int i = 1; i < 40; ++i) bands.push_back({i / 40.0, {}, 0.0});
  for (Eigen::Index k = 0; k < points.cols(); ++k) {
    const auto& q = uv[static_cast<std::size_t>(k)];
    if (q.y() <= 0.8) continue;
    for (Band& b : bands) {
      if (std::abs(q.x() - b.u) < 0.025) {
        b.z.push_back(points(2, k));
        b.v_max = std::max(b.v_max, q.y());
      }
    }
  }
  std::vector<std::size_t> counts;
  for (const Band& b : bands) counts.push_back(b.z.size());
  std::nth_element(counts.begin(), counts.begin() + counts.size() / 2, counts.end());
  const std::size_t median = counts[counts.size() / 2];
  std::vector<std::pair<double, double>> out;
  // A band next to one without a target is at the rim of the gap, which cuts its top
  // too (it came out up to 0.7 mm low): none either.
  std::vector<bool> full, held;
  for (const Band& b : bands) {
    full.push_back(!(b.z.size() < 3 || 2 * b.z.size() < median || b.v_max < 0.95));
  }
  for (std::size_t i = 0; i < bands.size(); ++i) {
    held.push_back(full[i] && (i == 0 || full[i - 1]) && (i + 1 == bands.size() || full[i + 1]));
    if (!held.back()) continue;
    Band& b = bands[i];
    std::partial_sort(b.z.begin(), b.z.begin() + 2, b.z.end(), std::greater<>());
    out.emplace_back(b.u, 0.5 * (b.z[0] + b.z[1]));
  }
  // A run of bands without a target (a missing patch on the free edge, at the coaptation
  // point or next to a commissure): bridged by a parabola in u through the targets within
  // 0.2 of the run on either side (at least three on each; at an end, the commissure's
  // height at u = 0 or 1 stands for that side), so the patch neither sags into the gap nor
  // runs on above the points next to a commissure.
  std::vector<std::pair<double, double>> bridged;
  for (std::size_t i = 0; i < bands.size();) {
    if (held[i]) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < bands.size() && !held[j]) ++j;
    {
      const double lo = bands[i].u, hi = bands[j - 1].u;
      std::vector<std::pair<double, double>> near;
      int left = 0, right = 0;
      if (i == 0) {
        near.emplace_back(0.0, z_start);
        left = 3;
      }
      if (j == bands.size()) {
        near.emplace_back(1.0, z_end);
        right = 3;
      }
      for (const auto& [u, z] : out) {
        if (u < lo && u >= lo - 0.2) {
          near.emplace_back(u, z);
          ++left;
        }
        if (u > hi && u <= hi + 0.2) {
          near.emplace_back(u, z);
          ++right;
        }
      }
      if (left >= 3 && right >= 3) {
        const double mid = 0.5 * (lo + hi);
        Eigen::MatrixXd a(static_cast<Eigen::Index>(near.size()), 3);
        Eigen::VectorXd rhs(a.rows());
        for (std::size_t k = 0; k < near.size(); ++k) {
          const double d = near[k].first - mid;
          a.row(static_cast<Eigen::Index>(k)) << 1.0, d, d * d;
          rhs(static_cast<Eigen::Index>(k)) = near[k].second;
        }
        const Eigen::Vector3d c = a.colPivHouseholderQr().solve(rhs);
        for (std::size_t k = i; k < j; ++k) {
          const double d = bands[k].u - mid;
          bridged.emplace_back(bands[k].u, c(0) + c(1) * d + c(2) * d * d);
        }
      }
    }
    i = j;
  }
  out.insert(out.end(), bridged.begin(), bridged.end());
  return out;
}

}  // namespace

LeafletSurfaceFit fit_leaflet_surface(const std::string& leaflet, const Eigen::Matrix3Xd& points,
                                      const std::vector<AttachmentSample>& attachment,
                                      const Eigen::Vector3d& c1, const Eigen::Vector3d& c2,
                                      const Eigen::Vector2d& coaptation,
                                      const std::optional<Eigen::Vector3d>& fused_commissure,
                                      const LeafletFitParameters& p0) {
  // Control points along the free edge in proportion to the leaflet's span between its
  // commissures (a bicuspid conjoint cusp spans up to 240 deg).
  const LeafletFitParameters& p = p0;
  double span = std::atan2(c2.y(), c2.x()) - std::atan2(c1.y(), c1.x());
  while (span <= 0.0) span += 2 * kPi;
  const int control_u =
      std::max(p.control_v,
               static_cast<int>(std::lround(p.control_u_per_120_deg * span / (2.0 * kPi / 3.0))));
  const TopView top(attachment, c1, c2, coaptation);
  Boundary boundary;
  LeafletSurfaceFit fit;
  fit.leaflet = leaflet;
  if (fused_commissure) {
    // The attachment line kinks at the vestigial commissure, and the leaflet with it along
    // the line from there toward the free edge: a u knot of multiplicity 3 there (C0), with
    // two more control points so the spans stay as long.
    const double u = top.u_of(std::atan2(fused_commissure->y(), fused_commissure->x()));
    if (u > 0.1 && u < 0.9) {
      fit.surface = BSplineSurface(BSplineSurface::clamped_knots(control_u + 2, 3, u), p.control_v);
      std::vector<double> values;
      const int first =
          BSplineSurface::basis(fit.surface.knots_u(), 3, fit.surface.nu(), u, values);
      for (int a = 0; a <= 3; ++a) {
        if (values[static_cast<std::size_t>(a)] > 0.999) boundary.crease_column = first + a;
      }
      boundary.fused_commissure.emplace(u, *fused_commissure);
    }
  }
  if (boundary.crease_column < 0) fit.surface = BSplineSurface(control_u, p.control_v);
  fit.points = static_cast<std::size_t>(points.cols());
  if (points.cols() < 3 * fit.surface.nu() * fit.surface.nv()) {
    ErrorContext where;
    where.field = "leaflet-" + leaflet;
    throw Error("has " + std::to_string(points.cols()) + " points, too few for a " +
                    std::to_string(fit.surface.nu()) + " x " + std::to_string(fit.surface.nv()) +
                    " control-point patch",
                where,
                "check the leaflet's label; at 0.5 mm spacing a leaflet has 1000-1600 points");
  }
  std::vector<Eigen::Vector2d> uv = initial_parameters(points, top);
  boundary.c1 = c1;
  boundary.c2 = c2;
  for (const AttachmentSample& a : attachment) {
    const double u = top.u_of(a.theta);
    if (u <= 0.0 || u >= 1.0) continue;
    boundary.attachment.emplace_back(
        u, Eigen::Vector3d(a.radius * std::cos(a.theta), a.radius * std::sin(a.theta), a.height));
  }
  // The free edge on the coaptation lines, but not within 1 mm of the coaptation point,
  // where a closed free edge rounds the corner between the two lines (the nodule); a
  // bicuspid's free edge runs straight through it (a turn under 10 deg).
  const Eigen::Vector2d d1 = (c1.head<2>() - coaptation).normalized(),
                        d2 = (c2.head<2>() - coaptation).normalized();
  const bool corner_at_coaptation = d1.dot(d2) > std::cos(kPi - 10.0 * kPi / 180.0);
  for (int i = 1; i < 40; ++i) {
    const double u = i / 40.0;
    const Eigen::Vector2d f = top.free_edge(u);
    if (corner_at_coaptation && (f - coaptation).norm() < 1.0) continue;
    // Closed leaflets touch along the line, so their mid-surfaces end half a thickness short
    // of it: move the target that far toward the leaflet's own wall.
    const Eigen::Vector2d inward = (top.attachment(u) - f).normalized();
    boundary.free_edge.emplace_back(u, f + p.free_edge_inset * inward);
  }
  for (int round = 0; round < p.iterations; ++round) {
    if (round > 0) boundary.free_edge_height = free_edge_heights(points, uv, c1.z(), c2.z());
    fit_control_points(fit.surface, points, uv, p.smoothing, boundary);
    for (Eigen::Index k = 0; k < points.cols(); ++k) {
      uv[static_cast<std::size_t>(k)] =
          fit.surface.closest(points.col(k), uv[static_cast<std::size_t>(k)]);
    }
  }
  double sum = 0.0;
  for (Eigen::Index k = 0; k < points.cols(); ++k) {
    const auto& q = uv[static_cast<std::size_t>(k)];
    const double d = (fit.surface.point(q.x(), q.y()) - points.col(k)).norm();
    sum += d * d;
    fit.max_residual = std::max(fit.max_residual, d);
  }
  fit.rms_residual = std::sqrt(sum / static_cast<double>(points.cols()));
  return fit;
}

std::vector<LeafletSurfaceFit> fit_leaflet_surfaces(const ValveFrame& frame,
                                                    const std::vector<LeafletPoints>& leaflets,
                                                    const LeafletFitParameters& parameters) {
  auto commissure = [&](const std::string& a, const std::string& b) -> const NamedPoint* {
    for (const NamedPoint& c : frame.commissures) {
      if (c.name == "commissure-" + a + "-" + b) return &c;
    }
    return nullptr;
  };
  std::vector<Eigen::Matrix3Xd> local;
  for (const LeafletPoints& l : leaflets) {
    Eigen::Matrix3Xd m(3, l.points.cols());
    for (Eigen::Index i = 0; i < l.points.cols(); ++i) m.col(i) = frame.to_frame(l.points.col(i));
    local.push_back(std::move(m));
  }
  // The coaptation point (top view, frame).
  Eigen::Vector2d coaptation = Eigen::Vector2d::Zero();
  if (leaflets.size() == 2) {
    coaptation = 0.5 * (frame.to_frame(frame.commissures[0].position).head<2>() +
                        frame.to_frame(frame.commissures[1].position).head<2>());
  } else {
    for (const Eigen::Matrix3Xd& m : local) {
      std::vector<std::pair<double, Eigen::Index>> radius;
      for (Eigen::Index i = 0; i < m.cols(); ++i) radius.emplace_back(m.col(i).head<2>().norm(), i);
      const std::size_t n = std::min<std::size_t>(10, radius.size());
      std::partial_sort(radius.begin(), radius.begin() + static_cast<std::ptrdiff_t>(n),
                        radius.end());
      Eigen::Vector2d inner = Eigen::Vector2d::Zero();
      for (std::size_t i = 0; i < n; ++i) inner += m.col(radius[i].second).head<2>();
      coaptation += inner / static_cast<double>(n);
    }
    coaptation /= static_cast<double>(local.size());
  }
  std::vector<LeafletSurfaceFit> out;
  for (std::size_t k = 0; k < leaflets.size(); ++k) {
    const std::string& name = leaflets[k].name;
    const NamedPoint* c1 = nullptr;
    const NamedPoint* c2 = nullptr;
    for (const LeafletPoints& other : leaflets) {
      if (other.name == name) continue;
      if (const NamedPoint* c = commissure(other.name, name)) c1 = c;
      if (const NamedPoint* c = commissure(name, other.name)) c2 = c;
    }
    const auto att = std::find_if(frame.attachment.begin(), frame.attachment.end(),
                                  [&](const auto& a) { return a.leaflet == name; });
    if (c1 == nullptr || c2 == nullptr || att == frame.attachment.end()) {
      ErrorContext where;
      where.field = "leaflet-" + name;
      throw Error("has no commissures or attachment line in the valve frame", where,
                  "check that the frame was found for these leaflets");
    }
    std::optional<Eigen::Vector3d> fused;
    for (const NamedPoint& f : frame.fused_commissures) {
      if (f.name == "fused-commissure-" + name) fused = frame.to_frame(f.position);
    }
    out.push_back(fit_leaflet_surface(name, local[k], att->samples, frame.to_frame(c1->position),
                                      frame.to_frame(c2->position), coaptation, fused, parameters));
  }
  return out;
}

double surface_area(const BSplineSurface& s) {
  // Gauss-Legendre, 4 points per cell of a 16 x 16 grid.
  const double g[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                       0.8611363115940526};
  const double w[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                       0.3478548451374538};
  const int cells = 16;
  const double h = 1.0 / cells;
  double area = 0.0;
  for (int cu = 0; cu < cells; ++cu) {
    for (int cv = 0; cv < cells; ++cv) {
      for (int a = 0; a < 4; ++a) {
        for (int b = 0; b < 4; ++b) {
          const double u = (cu + 0.5 * (1 + g[a])) * h, v = (cv + 0.5 * (1 + g[b])) * h;
          Eigen::Vector3d p, su, sv;
          s.derivatives(u, v, p, su, sv);
          area += w[a] * w[b] * 0.25 * h * h * su.cross(sv).norm();
        }
      }
    }
  }
  return area;
}

}  // namespace valvesim::preprocess
