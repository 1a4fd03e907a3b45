#include "preprocess/frame/valve_frame.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <unordered_map>

#include "common/core/error.hpp"
#include "common/core/log.hpp"

namespace valvesim::preprocess {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
// The attachment lines are fitted by straight lines over this angle next to a commissure:
// they curve up into the tip (convex), so a longer window puts the meeting point lower
// (about 0.1 mm per side at 15 deg for the Thubrikar-type crown, 0.4 mm at 25 deg), a
// shorter one lets noise in.
// A window holds the attachment only when the leaflet's outermost points come this close
// to the wall; farther, the leaflet's points near the wall are missing (a gap in the cloud)
// or the window sees a free edge running past the wall (a bicuspid chord).
constexpr double kWallContact = 1.0;  // mm
constexpr double kCommissureWindow = 25.0 * kPi / 180.0;

struct Circle {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0.0;
  double rms = 0.0;  ///< RMS radial misfit
};

// Algebraic (Kasa) circle fit: minimises sum (x^2 + y^2 + D x + E y + F)^2.
std::optional<Circle> fit_circle(const std::vector<Eigen::Vector2d>& p) {
  if (p.size() < 8) return std::nullopt;
  Eigen::MatrixXd a(static_cast<Eigen::Index>(p.size()), 3);
  Eigen::VectorXd b(static_cast<Eigen::Index>(p.size()));
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    a.row(r) << p[i].x(), p[i].y(), 1.0;
    b(r) = -p[i].squaredNorm();
  }
  const Eigen::Vector3d x = a.colPivHouseholderQr().solve(b);
  Circle c;
  c.centre = Eigen::Vector2d(-0.5 * x(0), -0.5 * x(1));
  const double r2 = c.centre.squaredNorm() - x(2);
  if (!(r2 > 0.0)) return std::nullopt;
  c.radius = std::sqrt(r2);
  double sum = 0.0;
  for (const auto& q : p) sum += std::pow((q - c.centre).norm() - c.radius, 2);
  c.rms = std::sqrt(sum / static_cast<double>(p.size()));
  return c;
}

double wrap(double angle) {
  while (angle > kPi) angle -= 2 * kPi;
  while (angle <= -kPi) angle += 2 * kPi;
  return angle;
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

double percentile(std::vector<double> v, double q) {
  const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[static_cast<std::size_t>(k)];
}

// Least-squares line y = c0 + c1 (x - x0).
struct Line {
  double c0 = 0.0, c1 = 0.0;
};
std::optional<Line> fit_line(const std::vector<double>& x, const std::vector<double>& y,
                             double x0) {
  if (x.size() < 3) return std::nullopt;
  Eigen::MatrixXd a(static_cast<Eigen::Index>(x.size()), 2);
  Eigen::VectorXd b(static_cast<Eigen::Index>(x.size()));
  for (std::size_t i = 0; i < x.size(); ++i) {
    a.row(static_cast<Eigen::Index>(i)) << 1.0, x[i] - x0;
    b(static_cast<Eigen::Index>(i)) = y[i];
  }
  const Eigen::Vector2d c = a.colPivHouseholderQr().solve(b);
  return Line{c(0), c(1)};
}

// Where two attachment lines rising into a tip meet (a commissure, or the vestigial
// commissure between the two sinuses of a conjoint cusp): samples (xa, za) before the tip,
// (xb, zb) after it, angles about `ref`. Both sides curve up into the tip (convex): one
// parabola per side with a shared curvature, so that their difference is a line and they
// meet once; when that fit is not convex, the straight lines la, lb. The angle is kept in
// [lo, hi]; returns it and sets `height`.
double tip_angle_height(const std::vector<double>& xa, const std::vector<double>& za,
                        const std::vector<double>& xb, const std::vector<double>& zb, double ref,
                        double lo, double hi, const Line& la, const Line& lb, double& height,
                        std::function<double(double)>* height_at = nullptr) {
  Eigen::MatrixXd joint(static_cast<Eigen::Index>(xa.size() + xb.size()), 5);
  Eigen::VectorXd rhs(joint.rows());
  joint.setZero();
  for (std::size_t i = 0; i < xa.size(); ++i) {
    const double d = xa[i] - ref;
    joint.row(static_cast<Eigen::Index>(i)) << 1.0, d, 0.0, 0.0, d * d;
    rhs(static_cast<Eigen::Index>(i)) = za[i];
  }
  for (std::size_t i = 0; i < xb.size(); ++i) {
    const double d = xb[i] - ref;
    const auto row = static_cast<Eigen::Index>(xa.size() + i);
    joint.row(row) << 0.0, 0.0, 1.0, d, d * d;
    rhs(row) = zb[i];
  }
  const Eigen::VectorXd c = joint.colPivHouseholderQr().solve(rhs);
  double theta = std::clamp(ref + (lb.c0 - la.c0) / (la.c1 - lb.c1), lo, hi);
  height = la.c0 + la.c1 * (theta - ref);
  // The mean of the two sides' heights at an angle.
  std::function<double(double)> both = [la, lb, ref](double t) {
    return 0.5 * (la.c0 + la.c1 * (t - ref) + lb.c0 + lb.c1 * (t - ref));
  };
  if (c(1) - c(3) > 0.0 && c(4) >= 0.0) {
    theta = std::clamp(ref + (c(2) - c(0)) / (c(1) - c(3)), lo, hi);
    const double d = theta - ref;
    height = c(0) + c(1) * d + c(4) * d * d;
    both = [c, ref](double t) {
      const double e = t - ref;
      return 0.5 * (c(0) + c(1) * e + c(2) + c(3) * e) + c(4) * e * e;
    };
  }
  if (height_at != nullptr) *height_at = both;
  return theta;
}

Error frame_error(const std::string& structure, const std::string& problem,
                  const std::string& fix) {
  ErrorContext where;
  where.field = structure;
  return Error(problem, where, fix);
}

struct Basis {
  Eigen::Vector3d origin, ex, ey, ez;
  Eigen::Vector3d local(const Eigen::Vector3d& x) const {
    const Eigen::Vector3d d = x - origin;
    return {d.dot(ex), d.dot(ey), d.dot(ez)};
  }
  Eigen::Vector3d global(double theta, double radius, double height) const {
    return origin + radius * (std::cos(theta) * ex + std::sin(theta) * ey) + height * ez;
  }
};

Basis basis_for(const Eigen::Vector3d& origin, const Eigen::Vector3d& axis) {
  Basis b;
  b.origin = origin;
  b.ez = axis.normalized();
  const Eigen::Vector3d trial =
      std::abs(b.ez.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  b.ex = (trial - trial.dot(b.ez) * b.ez).normalized();
  b.ey = b.ez.cross(b.ex);
  return b;
}

struct Slice {
  double height;
  Circle circle;
  std::size_t count;
};

std::vector<Slice> slice_circles(const Eigen::Matrix3Xd& points, const Basis& basis, double width) {
  double lo = 1e300, hi = -1e300;
  std::vector<Eigen::Vector3d> local(static_cast<std::size_t>(points.cols()));
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    local[static_cast<std::size_t>(i)] = basis.local(points.col(i));
    lo = std::min(lo, local[static_cast<std::size_t>(i)].z());
    hi = std::max(hi, local[static_cast<std::size_t>(i)].z());
  }
  const int n = std::max(1, static_cast<int>(std::ceil((hi - lo) / width)));
  std::vector<std::vector<Eigen::Vector2d>> bins(static_cast<std::size_t>(n));
  for (const auto& x : local) {
    const int k = std::clamp(static_cast<int>((x.z() - lo) / width), 0, n - 1);
    bins[static_cast<std::size_t>(k)].push_back(x.head<2>());
  }
  std::vector<Slice> out;
  for (int k = 0; k < n; ++k) {
    const auto c = fit_circle(bins[static_cast<std::size_t>(k)]);
    if (c && bins[static_cast<std::size_t>(k)].size() >= 30) {
      out.push_back({lo + (k + 0.5) * width, *c, bins[static_cast<std::size_t>(k)].size()});
    }
  }
  return out;
}

// Root points in cylindrical coordinates about the provisional axis, sorted by angle, for
// angular-range queries.
struct RootCylinder {
  std::vector<Eigen::Vector3d> points;  // theta in (-pi, pi], r, z; sorted by theta

  RootCylinder(const Eigen::Matrix3Xd& root, const Basis& basis) {
    for (Eigen::Index i = 0; i < root.cols(); ++i) {
      const Eigen::Vector3d l = basis.local(root.col(i));
      points.emplace_back(std::atan2(l.y(), l.x()), l.head<2>().norm(), l.z());
    }
    std::sort(points.begin(), points.end(),
              [](const auto& a, const auto& b) { return a.x() < b.x(); });
  }
  /// (radius, height) of the root points with angle in [lo, hi] (any real angles) and
  /// height in [z_lo, z_hi].
  std::vector<Eigen::Vector2d> radii(double lo, double hi, double z_lo, double z_hi) const {
    std::vector<Eigen::Vector2d> out;
    auto gather = [&](double a, double b) {
      auto it = std::lower_bound(points.begin(), points.end(), a,
                                 [](const Eigen::Vector3d& p, double t) { return p.x() < t; });
      for (; it != points.end() && it->x() <= b; ++it) {
        if (it->z() >= z_lo && it->z() <= z_hi) out.emplace_back(it->y(), it->z());
      }
    };
    const double width = std::max(0.0, hi - lo);
    lo = wrap(lo);
    hi = lo + width;
    if (hi <= kPi) {
      gather(lo, hi);
    } else {
      gather(lo, kPi);
      gather(-kPi, hi - 2 * kPi);
    }
    return out;
  }
};

// Counts of points near a position: a hash of 1 mm cells.
class DensityGrid {
 public:
  void add(const Eigen::Vector3d& x) { cells_[key(cell(x))].push_back(x); }
  std::size_t count_within(const Eigen::Vector3d& x, double radius) const {
    const auto c = cell(x);
    const long reach = static_cast<long>(std::ceil(radius));
    std::size_t n = 0;
    for (long i = -reach; i <= reach; ++i) {
      for (long j = -reach; j <= reach; ++j) {
        for (long k = -reach; k <= reach; ++k) {
          const auto it = cells_.find(key({c[0] + i, c[1] + j, c[2] + k}));
          if (it == cells_.end()) continue;
          for (const auto& y : it->second) n += (y - x).squaredNorm() <= radius * radius;
        }
      }
    }
    return n;
  }

 private:
  static std::array<long, 3> cell(const Eigen::Vector3d& x) {
    return {static_cast<long>(std::floor(x.x())), static_cast<long>(std::floor(x.y())),
            static_cast<long>(std::floor(x.z()))};
  }
  static std::uint64_t key(const std::array<long, 3>& c) {
    const auto part = [](long v) { return static_cast<std::uint64_t>(v + (1L << 20)) & 0x1fffff; };
    return part(c[0]) | (part(c[1]) << 21) | (part(c[2]) << 42);
  }
  std::unordered_map<std::uint64_t, std::vector<Eigen::Vector3d>> cells_;
};

// The angle at which the line where leaflets a and b meet in top view (their coaptation
// line, from the valve centre to their commissure) reaches the radius rc: in 1 mm bins of
// the distance s along the direction theta0, between 35 % and 85 % of rc, the boundary is
// midway between a's points (the 90th percentile of their offset across the direction) and
// b's (the 10th); a line through those midpoints (at least 4 bins) is followed to s = rc.
std::optional<double> coaptation_angle(const std::vector<LeafletPoints>& leaflets,
                                       const std::string& a, const std::string& b,
                                       const Basis& basis, double theta0, double rc) {
  const Eigen::Vector2d dir(std::cos(theta0), std::sin(theta0)), across(-dir.y(), dir.x());
  const double s_lo = 0.35 * rc, s_hi = 0.85 * rc;
  const int bins = static_cast<int>(std::floor(s_hi - s_lo));
  if (bins < 4) return std::nullopt;
  std::vector<std::vector<double>> wa(static_cast<std::size_t>(bins)), wb(wa.size());
  for (const LeafletPoints& l : leaflets) {
    const bool is_a = l.name == a, is_b = l.name == b;
    if (!is_a && !is_b) continue;
    for (Eigen::Index i = 0; i < l.points.cols(); ++i) {
      const Eigen::Vector2d q = basis.local(l.points.col(i)).head<2>();
      const double s = q.dot(dir), w = q.dot(across);
      if (s < s_lo || s >= s_lo + bins || std::abs(w) > 4.0) continue;
      (is_a ? wa : wb)[static_cast<std::size_t>(s - s_lo)].push_back(w);
    }
  }
  std::vector<double> xs, ws;
  for (int k = 0; k < bins; ++k) {
    auto& pa = wa[static_cast<std::size_t>(k)];
    auto& pb = wb[static_cast<std::size_t>(k)];
    if (pa.size() < 5 || pb.size() < 5) continue;
    std::sort(pa.begin(), pa.end());
    std::sort(pb.begin(), pb.end());
    const double edge_a = pa[static_cast<std::size_t>(0.9 * static_cast<double>(pa.size() - 1))];
    const double edge_b = pb[static_cast<std::size_t>(0.1 * static_cast<double>(pb.size() - 1))];
    xs.push_back(s_lo + k + 0.5);
    ws.push_back(0.5 * (edge_a + edge_b));
  }
  const auto line = fit_line(xs, ws, rc);
  if (xs.size() < 4 || !line) return std::nullopt;
  return theta0 + std::atan2(line->c0, rc);
}

// The attachment line of one leaflet: where the leaflet meets the wall, every 2 degrees
// about the axis. In a window of +-3 degrees, the leaflet points within 2 mm of the
// outermost ones are fitted by a plane z = a + b (r - r_ref) + c (theta - theta_c) (the
// leaflet near the wall, with the attachment line's slope along the window), which is
// evaluated at the wall radius (a line r(z) through the window's root points near that
// height, at that height) and theta_c. Windows whose outermost leaflet points stay more than
// kWallContact inside the wall hold no attachment.
std::vector<AttachmentSample> attachment_line(const Eigen::Matrix3Xd& points, const Basis& basis,
                                              const RootCylinder& root) {
  std::vector<Eigen::Vector3d> cyl;  // phi (about the leaflet's mean direction), r, z
  Eigen::Vector2d mean_dir = Eigen::Vector2d::Zero();
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const Eigen::Vector3d l = basis.local(points.col(i));
    const double r = l.head<2>().norm();
    if (r > 0) mean_dir += l.head<2>() / r;
    cyl.emplace_back(std::atan2(l.y(), l.x()), r, l.z());
  }
  const double theta_m = std::atan2(mean_dir.y(), mean_dir.x());
  for (auto& c : cyl) c.x() = wrap(c.x() - theta_m);
  std::sort(cyl.begin(), cyl.end(), [](const auto& a, const auto& b) { return a.x() < b.x(); });
  const double half = 3.0 * kDeg, step = 2.0 * kDeg;
  std::vector<AttachmentSample> out;
  std::vector<std::size_t> counts;
  for (double centre = -kPi + half; centre <= kPi - half; centre += step) {
    auto first = std::lower_bound(cyl.begin(), cyl.end(), centre - half,
                                  [](const Eigen::Vector3d& p, double t) { return p.x() < t; });
    std::vector<Eigen::Vector3d> window;
    for (auto it = first; it != cyl.end() && it->x() <= centre + half; ++it) window.push_back(*it);
    if (window.size() < 8) continue;
    std::vector<double> radii;
    for (const auto& c : window) radii.push_back(c.y());
    std::sort(radii.begin(), radii.end(), std::greater<>());
    const double r_ref = radii[2];  // a stray point or two beyond the wall do not count
    std::vector<Eigen::Vector3d> near;
    for (const auto& c : window) {
      if (c.y() > r_ref - 2.0 && c.y() < r_ref + 0.6) near.push_back(c);
    }
    if (near.size() < 6) continue;
    // The near-wall points must fill the window in angle (at the edge of a gap in the cloud
    // they crowd to one side, and the fit would lean over the gap).
    double lo_phi = 1e9, hi_phi = -1e9, mean_phi = 0.0;
    for (const auto& c : near) {
      lo_phi = std::min(lo_phi, c.x());
      hi_phi = std::max(hi_phi, c.x());
      mean_phi += c.x();
    }
    mean_phi /= static_cast<double>(near.size());
    if (hi_phi - lo_phi < 4.0 * kDeg || std::abs(mean_phi - centre) > 1.0 * kDeg) continue;
    Eigen::MatrixXd a(static_cast<Eigen::Index>(near.size()), 3);
    Eigen::VectorXd rhs(static_cast<Eigen::Index>(near.size()));
    for (std::size_t i = 0; i < near.size(); ++i) {
      a.row(static_cast<Eigen::Index>(i)) << 1.0, near[i].y() - r_ref, near[i].x() - centre;
      rhs(static_cast<Eigen::Index>(i)) = near[i].z();
    }
    const Eigen::Vector3d fit = a.colPivHouseholderQr().solve(rhs);
    double z_att = fit(0);
    double r_wall = -1.0;
    for (int pass = 0; pass < 2; ++pass) {
      const std::vector<Eigen::Vector2d> wall =
          root.radii(theta_m + centre - half, theta_m + centre + half, z_att - 1.5, z_att + 1.5);
      if (wall.size() < 5) break;  // a gap in the root: no wall to meet
      // The wall's radius at the attachment height: a line r(z) through the window's root
      // points (the wall slopes where a sinus or the junction begins).
      std::vector<double> wr, wz;
      for (const auto& w : wall) {
        wr.push_back(w.x());
        wz.push_back(w.y());
      }
      const auto wall_line = fit_line(wz, wr, z_att);
      r_wall = wall_line ? wall_line->c0 : median(wr);
      // Continue the leaflet at most 3 mm to the wall.
      z_att = fit(0) + fit(1) * std::clamp(r_wall - r_ref, -3.0, 3.0);
    }
    // Only where the leaflet reaches the wall: near a bicuspid commissure the conjoint
    // cusp's free edge runs along the chord past the commissure's angle, inside the wall.
    if (r_wall < 0.0 || r_wall - r_ref > kWallContact) continue;
    out.push_back({theta_m + centre, z_att, r_wall});
    counts.push_back(near.size());
  }
  // Windows at the edge of a gap in the cloud keep only part of their points near the wall
  // and misplace the attachment: drop those with under half the typical count.
  if (!counts.empty()) {
    std::vector<double> c(counts.begin(), counts.end());
    const double typical = median(c);
    std::vector<AttachmentSample> kept;
    for (std::size_t i = 0; i < out.size(); ++i) {
      if (static_cast<double>(counts[i]) >= 0.5 * typical) kept.push_back(out[i]);
    }
    out = std::move(kept);
  }
  return out;
}

}  // namespace

Eigen::Vector3d ValveFrame::to_frame(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d d = x - annulus_centre;
  const Eigen::Vector3d y_axis = annulus_normal.cross(x_axis);
  return {d.dot(x_axis), d.dot(y_axis), d.dot(annulus_normal)};
}

Eigen::Vector3d ValveFrame::from_frame(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d y_axis = annulus_normal.cross(x_axis);
  return annulus_centre + x.x() * x_axis + x.y() * y_axis + x.z() * annulus_normal;
}

ValveFrame find_valve_frame(const Eigen::Matrix3Xd& root, const Eigen::Matrix3Xd& normals,
                            const std::vector<LeafletPoints>& leaflets) {
  if (root.cols() < 200) {
    throw frame_error("root", "has too few points to find the valve axis",
                      "give the root lumen's points (a few thousand at 0.5 mm spacing)");
  }
  // 1. Axis direction from the normals, then a line through round slices' centres.
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (Eigen::Index i = 0; i < normals.cols(); ++i)
    m += normals.col(i) * normals.col(i).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m);
  Eigen::Vector3d axis = eig.eigenvectors().col(0);
  Basis basis = basis_for(root.rowwise().mean(), axis);
  std::vector<Slice> slices = slice_circles(root, basis, 1.0);
  std::vector<Eigen::Vector3d> centres;
  for (const Slice& s : slices) {
    if (s.circle.rms < 0.25) {
      centres.push_back(basis.origin + s.circle.centre.x() * basis.ex +
                        s.circle.centre.y() * basis.ey + s.height * basis.ez);
    }
  }
  if (centres.size() < 4) {
    centres.clear();
    for (const Slice& s : slices) {
      centres.push_back(basis.origin + s.circle.centre.x() * basis.ex +
                        s.circle.centre.y() * basis.ey + s.height * basis.ez);
    }
  }
  if (centres.size() < 2) {
    throw frame_error("root", "does not look like a tube around the valve",
                      "check that the root label holds the lumen of the aortic root");
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& c : centres) mean += c;
  mean /= static_cast<double>(centres.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& c : centres) cov += (c - mean) * (c - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> line(cov);
  const Eigen::Vector3d along = line.eigenvectors().col(2);
  double spread = 0.0;
  for (const auto& c : centres) spread = std::max(spread, std::abs((c - mean).dot(axis)));
  if (spread > 5.0) axis = along.dot(axis) >= 0 ? along : Eigen::Vector3d(-along);

  if (leaflets.size() < 2) {
    throw frame_error(
        "leaflets",
        "a valve frame needs at least two leaflets, got " + std::to_string(leaflets.size()),
        "label each leaflet's points (patient.yaml lists the leaflets)");
  }
  // 2. Orientation from the leaflets' height distribution.
  std::vector<double> heights;
  for (const LeafletPoints& l : leaflets) {
    if (l.points.cols() < 100) {
      throw frame_error("leaflet-" + l.name, "has too few points to find its attachment line",
                        "check its label; a leaflet at 0.5 mm spacing has 1000-1600 points");
    }
    for (Eigen::Index i = 0; i < l.points.cols(); ++i)
      heights.push_back((l.points.col(i) - mean).dot(axis));
  }
  double sum = 0.0;
  for (double h : heights) sum += h;
  const double middle = 0.5 * (percentile(heights, 0.01) + percentile(heights, 0.99));
  if (sum / static_cast<double>(heights.size()) > middle) axis = -axis;
  basis = basis_for(mean, axis);

  // 3.-5. Attachment lines, nadirs, commissures.
  ValveFrame frame;
  struct Leaf {
    std::string name;
    std::vector<AttachmentSample> line;  // angles unwrapped, increasing
    double centre;
  };
  std::vector<Leaf> leaves;
  const RootCylinder root_cylinder(root, basis);
  // Attachment samples next to a gap in the cloud (a missing patch) are unreliable: keep
  // those with at least half the typical number of points (root and leaflets) within 2 mm.
  DensityGrid density;
  for (Eigen::Index i = 0; i < root.cols(); ++i) density.add(root.col(i));
  for (const LeafletPoints& l : leaflets) {
    for (Eigen::Index i = 0; i < l.points.cols(); ++i) density.add(l.points.col(i));
  }
  for (const LeafletPoints& l : leaflets) {
    Leaf leaf{l.name, attachment_line(l.points, basis, root_cylinder), 0.0};
    if (!leaf.line.empty()) {
      std::vector<double> counts;
      for (const auto& q : leaf.line) {
        counts.push_back(static_cast<double>(
            density.count_within(basis.global(q.theta, q.radius, q.height), 2.0)));
      }
      const double typical = median(counts);
      std::vector<AttachmentSample> kept;
      for (std::size_t i = 0; i < leaf.line.size(); ++i) {
        if (counts[i] >= 0.5 * typical) kept.push_back(leaf.line[i]);
      }
      leaf.line = std::move(kept);
    }
    if (leaf.line.size() < 10) {
      throw frame_error("leaflet-" + l.name, "covers too few angles about the valve axis",
                        "check its label and that the root's label is right");
    }
    leaf.centre = 0.5 * (leaf.line.front().theta + leaf.line.back().theta);
    if (log::debug_enabled()) {
      std::string text;
      for (const auto& q : leaf.line) {
        text += fmt::format(" ({:.1f} {:.2f} {:.2f})", q.theta / kDeg, q.height, q.radius);
      }
      log::debug("valve frame: leaflet {} attachment (deg, height, radius):{}", l.name, text);
    }
    leaves.push_back(std::move(leaf));
  }
  std::sort(leaves.begin(), leaves.end(),
            [](const Leaf& a, const Leaf& b) { return wrap(a.centre) < wrap(b.centre); });
  // Start with the first leaflet given, so the frame does not depend on the pose.
  const auto first = std::find_if(leaves.begin(), leaves.end(),
                                  [&](const Leaf& l) { return l.name == leaflets.front().name; });
  std::rotate(leaves.begin(), first, leaves.end());

  std::vector<NamedPoint> nadirs;
  for (const Leaf& leaf : leaves) {
    const auto& s = leaf.line;
    const std::size_t n = s.size();
    std::vector<double> z(n);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t a = i > 0 ? i - 1 : i, b = i + 1 < n ? i + 1 : i;
      z[i] = (s[a].height + s[i].height + s[b].height) / 3.0;
    }
    // Minima by topographic prominence: walking away from a point on either side until the
    // line gets lower than it, the highest point passed must be >= 3 mm above it on both
    // sides (a noisy dip on a slope has a lower point close by on one side). Of minima
    // within 10 degrees of each other, the lowest is kept.
    std::vector<std::size_t> minima;
    for (std::size_t i = 0; i < n; ++i) {
      double left = z[i], right = z[i];
      for (std::size_t j = i; j-- > 0 && z[j] >= z[i];) left = std::max(left, z[j]);
      for (std::size_t j = i + 1; j < n && z[j] >= z[i]; ++j) right = std::max(right, z[j]);
      if (std::min(left, right) < z[i] + 3.0) continue;
      if (!minima.empty() && s[i].theta - s[minima.back()].theta < 10.0 * kDeg) {
        if (z[i] < z[minima.back()]) minima.back() = i;
        continue;
      }
      minima.push_back(i);
    }
    int count = 0;
    for (std::size_t i : minima) {
      std::vector<double> x, y, r;
      for (const auto& q : s) {
        if (std::abs(q.theta - s[i].theta) <= 12.0 * kDeg) {
          x.push_back(q.theta);
          y.push_back(q.height);
          r.push_back(q.radius);
        }
      }
      double theta = s[i].theta, height = s[i].height;
      if (x.size() >= 5) {
        Eigen::MatrixXd a(static_cast<Eigen::Index>(x.size()), 3);
        Eigen::VectorXd b(static_cast<Eigen::Index>(x.size()));
        for (std::size_t k = 0; k < x.size(); ++k) {
          const double d = x[k] - s[i].theta;
          a.row(static_cast<Eigen::Index>(k)) << 1.0, d, d * d;
          b(static_cast<Eigen::Index>(k)) = y[k];
        }
        const Eigen::Vector3d c = a.colPivHouseholderQr().solve(b);
        if (c(2) > 0) {
          const double d = std::clamp(-c(1) / (2 * c(2)), -12.0 * kDeg, 12.0 * kDeg);
          theta = s[i].theta + d;
          height = c(0) + c(1) * d + c(2) * d * d;
        }
      }
      const double radius = median(r);
      ++count;
      std::string name = "nadir-";
      name += leaf.name;
      if (minima.size() > 1) {
        name += '-';
        name += std::to_string(count);
      }
      nadirs.push_back({name, basis.global(theta, radius, height)});
    }
    if (minima.empty()) {
      throw frame_error("leaflet-" + leaf.name,
                        "has no nadir: its attachment line has no low point",
                        "check its label; a closed leaflet dips to the annulus between its "
                        "commissures");
    }
    // A leaflet with two nadirs (a bicuspid conjoint cusp) spans two sinuses, whose
    // attachment lines meet in a vestigial commissure at the highest point between them:
    // fitted like a commissure, over up to 25 degrees each side (at most 4/5 of the way
    // down to either nadir).
    for (std::size_t g = 0; g + 1 < minima.size(); ++g) {
      std::size_t top = minima[g];
      for (std::size_t i = minima[g]; i <= minima[g + 1]; ++i) {
        if (z[i] > z[top]) top = i;
      }
      const double ref = s[top].theta;
      const double left = std::min(kCommissureWindow, 0.8 * (ref - s[minima[g]].theta));
      const double right = std::min(kCommissureWindow, 0.8 * (s[minima[g + 1]].theta - ref));
      std::vector<double> xa, za, ra, xb, zb, rb;
      for (const auto& q : s) {
        if (q.theta >= ref - left && q.theta <= ref) {
          xa.push_back(q.theta);
          za.push_back(q.height);
          ra.push_back(q.radius);
        }
        if (q.theta >= ref && q.theta <= ref + right) {
          xb.push_back(q.theta);
          zb.push_back(q.height);
          rb.push_back(q.radius);
        }
      }
      const auto la = fit_line(xa, za, ref), lb = fit_line(xb, zb, ref);
      if (!la || !lb || !(la->c1 > 0.0) || !(lb->c1 < 0.0)) {
        log::warn(
            "valve frame: leaflet {}: no vestigial commissure found between its nadirs (the "
            "attachment line does not rise into a tip there)",
            leaf.name);
        continue;
      }
      double height = 0.0;
      const double theta = tip_angle_height(xa, za, xb, zb, ref, ref - 0.5 * left,
                                            ref + 0.5 * right, *la, *lb, height);
      std::vector<double> radii = ra;
      radii.insert(radii.end(), rb.begin(), rb.end());
      std::string name = "fused-commissure-" + leaf.name;
      if (minima.size() > 2) {
        name += '-';
        name += std::to_string(g + 1);
      }
      frame.fused_commissures.push_back({name, basis.global(theta, median(radii), height)});
    }
  }

  for (std::size_t k = 0; k < leaves.size(); ++k) {
    const Leaf& a = leaves[k];
    const Leaf& b = leaves[(k + 1) % leaves.size()];
    const double end = a.line.back().theta;
    double start = b.line.front().theta;
    while (start < end - kPi) start += 2 * kPi;
    while (start > end + kPi) start -= 2 * kPi;
    const double ref = 0.5 * (end + start);
    std::vector<double> xa, za, ra, xb, zb, rb;
    for (const auto& q : a.line) {
      if (q.theta >= end - kCommissureWindow) {
        xa.push_back(q.theta);
        za.push_back(q.height);
        ra.push_back(q.radius);
      }
    }
    for (const auto& q : b.line) {
      const double t = start + (q.theta - b.line.front().theta);  // b's angles increase
      if (t <= start + kCommissureWindow) {
        xb.push_back(t);
        zb.push_back(q.height);
        rb.push_back(q.radius);
      }
    }
    const auto la = fit_line(xa, za, ref), lb = fit_line(xb, zb, ref);
    const auto fa = fit_line(xa, ra, ref), fb = fit_line(xb, rb, ref);
    if (!la || !lb || !fa || !fb || !(la->c1 > lb->c1)) {
      throw frame_error(
          "leaflet-" + a.name,
          "its attachment line and that of leaflet " + b.name + " do not meet in a commissure",
          "check the two leaflets' labels");
    }
    double height = 0.0;
    std::function<double(double)> height_at;
    double theta = tip_angle_height(xa, za, xb, zb, ref, end - 10.0 * kDeg, start + 10.0 * kDeg,
                                    *la, *lb, height, &height_at);
    // The leaflets' coaptation line gives the angle a second time, independently of the
    // steep attachment lines (whose meeting angle a small offset of either shifts by
    // degrees): the commissure is taken at the mean of the two angles, at the height of the
    // attachment fits there. Where they disagree by more than 5 degrees (a coaptation line
    // that is not straight near the wall), the attachment lines' angle stands.
    {
      const double rc = 0.5 * (fa->c0 + fa->c1 * (theta - ref) + fb->c0 + fb->c1 * (theta - ref));
      if (const auto coapt = coaptation_angle(leaflets, a.name, b.name, basis, theta, rc)) {
        log::debug(
            "valve frame: commissure {}-{}: coaptation line reaches the wall at {:.2f} deg, the "
            "attachment lines meet at {:.2f} deg",
            a.name, b.name, *coapt / kDeg, theta / kDeg);
        if (std::abs(*coapt - theta) < 5.0 * kDeg) {
          theta = 0.5 * (theta + *coapt);
          height = height_at(theta);
        }
      }
    }
    log::debug(
        "valve frame: commissure {}-{}: fits z = {:.3f} + {:.3f} dtheta ({} samples), {:.3f} + "
        "{:.3f} dtheta ({} samples) about {:.2f} deg; meet at {:.2f} deg, height {:.3f}",
        a.name, b.name, la->c0, la->c1, xa.size(), lb->c0, lb->c1, xb.size(), ref / kDeg,
        theta / kDeg, height);
    const double radius = 0.5 * (fa->c0 + fa->c1 * (theta - ref) + fb->c0 + fb->c1 * (theta - ref));
    frame.commissures.push_back(
        {"commissure-" + a.name + "-" + b.name, basis.global(theta, radius, height)});
  }
  frame.nadirs = nadirs;

  // 6. Annulus.
  Eigen::Vector3d q = Eigen::Vector3d::Zero();
  for (const auto& nd : nadirs) q += nd.position;
  q /= static_cast<double>(nadirs.size());
  Eigen::Vector3d normal = axis;
  if (nadirs.size() >= 3) {
    Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
    for (const auto& nd : nadirs) c += (nd.position - q) * (nd.position - q).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> plane(c);
    normal = plane.eigenvectors().col(0);
    if (normal.dot(axis) < 0) normal = -normal;
  }
  const Basis annulus = basis_for(q, normal);
  std::vector<Eigen::Vector2d> ring;
  for (Eigen::Index i = 0; i < root.cols(); ++i) {
    const Eigen::Vector3d l = annulus.local(root.col(i));
    if (std::abs(l.z()) < 0.75) ring.push_back(l.head<2>());
  }
  const auto ring_fit = fit_circle(ring);
  if (!ring_fit || ring.size() < 30) {
    throw frame_error("root", "has too few points at the annulus plane (through the nadirs)",
                      "check that the root's points reach down to the leaflets' lowest points");
  }
  frame.axis = axis;
  frame.annulus_normal = normal;
  frame.annulus_centre = q + ring_fit->centre.x() * annulus.ex + ring_fit->centre.y() * annulus.ey;
  frame.annulus_diameter = 2.0 * ring_fit->radius;
  Eigen::Vector3d to_first = frame.commissures.front().position - frame.annulus_centre;
  to_first -= to_first.dot(normal) * normal;
  frame.x_axis = to_first.normalized();

  // 7. Sinotubular junction: the first round slice above the most lobed one.
  const Basis centred = basis_for(frame.annulus_centre, normal);
  std::vector<Slice> above = slice_circles(root, centred, 1.0);
  double worst = -1.0, worst_height = 0.0;
  std::vector<std::pair<double, double>> lobing;  // height, binned-radius spread
  for (const Slice& s : above) {
    if (s.height < 0.0) continue;
    std::vector<std::vector<double>> bins(36);
    for (Eigen::Index i = 0; i < root.cols(); ++i) {
      const Eigen::Vector3d l = centred.local(root.col(i));
      if (std::abs(l.z() - s.height) > 0.5) continue;
      const Eigen::Vector2d d = l.head<2>() - s.circle.centre;
      const int k =
          std::clamp(static_cast<int>((std::atan2(d.y(), d.x()) + kPi) / (10.0 * kDeg)), 0, 35);
      bins[static_cast<std::size_t>(k)].push_back(d.norm());
    }
    double lo = 1e300, hi = -1e300;
    for (const auto& b : bins) {
      if (b.size() < 3) continue;
      const double middle_radius = median(b);
      lo = std::min(lo, middle_radius);
      hi = std::max(hi, middle_radius);
    }
    if (hi < lo) continue;
    lobing.emplace_back(s.height, hi - lo);
    if (hi - lo > worst) {
      worst = hi - lo;
      worst_height = s.height;
    }
  }
  frame.stj_found = false;
  frame.stj_centre = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  frame.stj_diameter = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < above.size(); ++i) {
    const Slice& s = above[i];
    if (s.height <= worst_height) continue;
    const auto it = std::find_if(lobing.begin(), lobing.end(),
                                 [&](const auto& p) { return p.first == s.height; });
    if (it == lobing.end() || it->second > 0.5) continue;
    frame.stj_centre = centred.origin + s.circle.centre.x() * centred.ex +
                       s.circle.centre.y() * centred.ey + s.height * centred.ez;
    frame.stj_diameter = 2.0 * s.circle.radius;
    frame.stj_found = true;
    break;
  }
  if (!frame.stj_found) {
    log::warn(
        "valve frame: no round slice of the root above the sinuses: the sinotubular "
        "junction is not found (does the root's cloud reach the ascending aorta?)");
  }

  // Attachment lines in frame angles and heights.
  const Eigen::Vector3d y_axis = normal.cross(frame.x_axis);
  for (const LeafletPoints& given : leaflets) {
    const Leaf& leaf = *std::find_if(leaves.begin(), leaves.end(),
                                     [&](const Leaf& l) { return l.name == given.name; });
    std::vector<AttachmentSample> samples;
    for (const auto& s : leaf.line) {
      const Eigen::Vector3d x = basis.global(s.theta, s.radius, s.height) - frame.annulus_centre;
      const Eigen::Vector3d l(x.dot(frame.x_axis), x.dot(y_axis), x.dot(normal));
      samples.push_back({std::atan2(l.y(), l.x()), l.z(), l.head<2>().norm()});
    }
    frame.attachment.push_back({leaf.name, std::move(samples)});
  }
  return frame;
}

}  // namespace valvesim::preprocess
