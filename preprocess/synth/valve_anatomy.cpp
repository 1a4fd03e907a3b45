#include "preprocess/synth/valve_anatomy.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "common/core/error.hpp"

namespace valvesim::synth {

namespace {

constexpr double kPi = std::numbers::pi;

double deg(double degrees) { return degrees * kPi / 180.0; }

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

Eigen::Vector2d on_circle(double radius, double theta) {
  return {radius * std::cos(theta), radius * std::sin(theta)};
}

Error parameter_error(const std::string& field, const std::string& value,
                      const std::string& problem, const std::string& fix) {
  ErrorContext where;
  where.field = field;
  where.value = value;
  return Error(problem, where, fix);
}

std::string number(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", x);
  return buffer;
}

}  // namespace

const char* valve_type_name(ValveType type) {
  switch (type) {
    case ValveType::tav:
      return "tav";
    case ValveType::bav:
      return "bav";
    case ValveType::bhv:
      return "bhv";
  }
  return "?";
}

ValveAnatomy::ValveAnatomy(const AnatomyParameters& parameters) : p_(parameters) {
  const RootParameters& root = p_.root;
  const double r = root.annulus_radius;
  if (!(r > 0.0)) {
    throw parameter_error("root.annulus_diameter", number(2 * r), "must be positive",
                          "give the annulus diameter in mm, e.g. 25 mm");
  }
  if (!(root.sinus_ratio > root.stj_ratio) || !(root.stj_ratio >= 1.0)) {
    throw parameter_error("root.sinus_ratio", number(root.sinus_ratio),
                          "the sinus radius must exceed the STJ radius (stj_ratio " +
                              number(root.stj_ratio) + ", itself >= 1)",
                          "use the Haj-Ali ratios 1.1 (STJ) and 1.4 (sinus), or similar");
  }
  commissure_height_ = root.commissure_height_ratio * r;
  if (p_.type == ValveType::bhv) {
    // The stent holds the leaflets on a circle of the annulus radius up to the posts; the
    // lumen widens to the STJ radius over 0.25 r above them (a modelling choice).
    z_lo_ = commissure_height_;
    z_hi_ = commissure_height_ + 0.25 * r;
  } else {
    // Native valves: the commissures sit at the sinotubular junction.
    z_lo_ = 0.0;
    z_hi_ = commissure_height_;
  }
  const double h1 = root.sinus_peak_height_ratio * r;
  if (!(h1 > 0.0 && h1 < z_hi_)) {
    throw parameter_error("root.sinus_peak_height_ratio", number(root.sinus_peak_height_ratio),
                          "the largest sinus radius must lie between the annulus and the top of "
                          "the sinuses (" +
                              number(z_hi_ / r) + " r)",
                          "use a ratio below " + number(z_hi_ / r) + ", e.g. 0.9 (Haj-Ali 2012)");
  }
  gamma_ = std::log(2.0) / std::log(z_hi_ / h1);
  bulge_ = root.sinus_ratio * r - pillar_radius(h1);
  const double H = commissure_height_;

  // ---- leaflet and sinus layout ----------------------------------------------------
  struct Span {
    std::string name;
    double a, b;
  };
  std::vector<Span> leaflet_spans;
  const double rc = pillar_radius(H);
  if (p_.type == ValveType::tav || p_.type == ValveType::bhv) {
    std::vector<double> angles = p_.cusp_angles_deg;
    if (p_.type == ValveType::bhv) angles = {120.0, 120.0, 120.0};
    if (angles.size() != 3) {
      throw parameter_error("leaflets.cusp_angles", std::to_string(angles.size()) + " values",
                            "a tricuspid valve needs three cusp angles (R, L, N)",
                            "give three angles that add up to 360 deg, e.g. [120, 120, 120]");
    }
    double sum = 0.0;
    for (double a : angles) {
      if (!(a >= 60.0 && a <= 170.0)) {
        throw parameter_error("leaflets.cusp_angles", number(a) + " deg",
                              "each cusp must span between 60 and 170 deg",
                              "give three angles in [60, 170] deg adding up to 360 deg");
      }
      sum += a;
    }
    if (std::abs(sum - 360.0) > 1e-6) {
      throw parameter_error("leaflets.cusp_angles", number(sum) + " deg in all",
                            "the cusp angles must add up to 360 deg", "adjust one of them");
    }
    const std::array<const char*, 3> names{"R", "L", "N"};
    double start = -deg(angles[0]) / 2.0;  // cusp R centred on theta = 0
    for (int k = 0; k < 3; ++k) {
      leaflet_spans.push_back({names[k], start, start + deg(angles[k])});
      sinuses_.push_back({start, start + deg(angles[k]), H, H, names[k]});
      start += deg(angles[k]);
    }
    coaptation_ = Eigen::Vector2d::Zero();
  } else {
    const double theta_c = p_.commissural_angle_deg;
    if (!(theta_c >= 120.0 && theta_c <= 180.0)) {
      throw parameter_error("leaflets.bav.commissural_angle", number(theta_c) + " deg",
                            "the commissural angle of a bicuspid valve must lie in [120, 180] deg",
                            "160-180 deg is symmetric, 140-159 asymmetric, 120-139 very asymmetric "
                            "(Michelena 2021)");
    }
    const std::array<std::string, 3> cusps{"R", "L", "N"};
    if (p_.bav_type == BavType::fused) {
      int fused_a = -1, fused_b = -1;
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
          if (i != j && p_.fusion == cusps[i] + "-" + cusps[j]) {
            fused_a = i;
            fused_b = j;
          }
        }
      }
      if (fused_a < 0) {
        throw parameter_error("leaflets.bav.fusion", p_.fusion, "is not a fusion pattern",
                              "use R-L (71 %), R-N (15 %) or L-N (3 %; Sievers & Schmidtke 2007)");
      }
      const int z = 3 - fused_a - fused_b;   // the non-fused cusp
      const double centre = deg(120.0 * z);  // nominal cusp centres R 0, L 120, N 240 deg
      const double half = deg(theta_c) / 2.0;
      const std::string first = cusps[(z + 1) % 3], second = cusps[(z + 2) % 3];
      const double hf = p_.fused_commissure_height_ratio * H;
      if (!(p_.fused_commissure_height_ratio > 0.0 && p_.fused_commissure_height_ratio <= 1.0)) {
        throw parameter_error("leaflets.bav.fused_commissure_height_ratio",
                              number(p_.fused_commissure_height_ratio), "must lie in (0, 1]",
                              "give the vestigial commissure's height as a fraction of the "
                              "commissure height");
      }
      leaflet_spans.push_back({cusps[z], centre - half, centre + half});
      leaflet_spans.push_back({first + second, centre + half, centre + 2 * kPi - half});
      sinuses_.push_back({centre - half, centre + half, H, H, cusps[z]});
      sinuses_.push_back({centre + half, centre + kPi, H, hf, first});
      sinuses_.push_back({centre + kPi, centre + 2 * kPi - half, hf, H, second});
    } else {
      const double centre = deg(90.0);
      const double half = deg(theta_c) / 2.0;
      leaflet_spans.push_back({"1", centre - half, centre + half});
      leaflet_spans.push_back({"2", centre + half, centre + 2 * kPi - half});
      for (const Span& s : leaflet_spans) sinuses_.push_back({s.a, s.b, H, H, s.name});
    }
    coaptation_ = 0.5 * (on_circle(rc, leaflet_spans[0].a) + on_circle(rc, leaflet_spans[0].b));
  }

  if (!p_.thicknesses.empty() && p_.thicknesses.size() != leaflet_spans.size()) {
    throw parameter_error("leaflets.thicknesses", std::to_string(p_.thicknesses.size()) + " values",
                          "needs one thickness per leaflet (" +
                              std::to_string(leaflet_spans.size()) + " for this valve)",
                          "give one value per leaflet in the order of the leaflet names, or leave "
                          "it out to use leaflets.thickness");
  }
  for (std::size_t k = 0; k < leaflet_spans.size(); ++k) {
    Leaflet leaflet;
    leaflet.name = leaflet_spans[k].name;
    leaflet.theta1 = leaflet_spans[k].a;
    leaflet.theta2 = leaflet_spans[k].b;
    leaflet.thickness = p_.thicknesses.empty() ? p_.thickness : p_.thicknesses[k];
    if (!(leaflet.thickness > 0.0)) {
      throw parameter_error("leaflets.thickness", number(leaflet.thickness), "must be positive",
                            "give the leaflet thickness in mm, e.g. 0.4 mm");
    }
    leaflet.raphe =
        p_.type == ValveType::bav && p_.bav_type == BavType::fused && k == 1 && p_.raphe.present;
    leaflets_.push_back(leaflet);
  }

  // ---- free edges ------------------------------------------------------------------
  const double tan_alpha = std::tan(deg(p_.free_edge_angle_deg));
  for (Leaflet& leaflet : leaflets_) {
    const Eigen::Vector2d c1 = on_circle(rc, leaflet.theta1), c2 = on_circle(rc, leaflet.theta2);
    const double straight = 0.5 * ((c1 - coaptation_).norm() + (c2 - coaptation_).norm());
    if (!p_.free_edge_length) {
      build_free_edge(leaflet, tan_alpha * straight);
      continue;
    }
    // Bisection on the drop for the given free-edge length (monotone in the drop).
    const double target = *p_.free_edge_length;
    build_free_edge(leaflet, 0.0);
    const double flat = free_edge_length_for(leaflet);
    build_free_edge(leaflet, 0.98 * H);
    const double deepest = free_edge_length_for(leaflet);
    if (!(target > flat && target < deepest)) {
      throw parameter_error(
          "leaflets.free_edge_length", number(target) + " mm",
          "is not reachable for leaflet " + leaflet.name + ": the free edge is " + number(flat) +
              " mm long when flat and " + number(deepest) +
              " mm when its centre drops to the annulus",
          "give a length between those, or leave it out to use leaflets.free_edge_angle");
    }
    double lo = 0.0, hi = 0.98 * H;
    for (int it = 0; it < 100; ++it) {
      const double mid = 0.5 * (lo + hi);
      build_free_edge(leaflet, mid);
      (free_edge_length_for(leaflet) < target ? lo : hi) = mid;
    }
    build_free_edge(leaflet, 0.5 * (lo + hi));
  }
  coaptation_height_ = H - leaflets_.front().edge.drop;
  for (const Leaflet& leaflet : leaflets_) {
    if (!(H - leaflet.edge.drop > 0.0)) {
      throw parameter_error(
          "leaflets.free_edge_angle", number(p_.free_edge_angle_deg) + " deg",
          "puts the coaptation point of leaflet " + leaflet.name + " below the annulus",
          "use a smaller free-edge angle (Thubrikar 1981: 34 deg)");
    }
  }

  // ---- belly: the bottom-surface angle at the nadirs ------------------------------
  const double tan_beta = std::tan(deg(p_.bottom_angle_deg));
  for (Leaflet& leaflet : leaflets_) {
    double belly = std::numeric_limits<double>::infinity();
    for (const Sinus& s : sinuses_) {
      double centre = 0.5 * (s.theta_a + s.theta_b);
      while (centre < leaflet.theta1) centre += 2 * kPi;
      if (centre > leaflet.theta2) continue;
      const double u = (centre - leaflet.theta1) / (leaflet.theta2 - leaflet.theta1);
      leaflet.belly = 0.0;
      const int k = static_cast<int>(&leaflet - leaflets_.data());
      const Eigen::Vector3d a = attachment_point(k, u), f = free_edge_point(k, u);
      const double h = (f.head<2>() - a.head<2>()).norm();
      belly = std::min(belly, (f.z() - a.z() - h * tan_beta) / (kPi * std::sin(kPi * u)));
    }
    leaflet.belly = std::isfinite(belly) ? std::max(0.0, belly) : 0.0;
  }
}

double ValveAnatomy::stj_radius() const { return p_.root.stj_ratio * p_.root.annulus_radius; }

double ValveAnatomy::pillar_radius(double z) const {
  const double r = p_.root.annulus_radius;
  return r + (stj_radius() - r) * smoothstep((z - z_lo_) / (z_hi_ - z_lo_));
}

const ValveAnatomy::Sinus& ValveAnatomy::sinus_at(double theta, double& t) const {
  const double start = sinuses_.front().theta_a;
  double x = std::fmod(theta - start, 2 * kPi);
  if (x < 0) x += 2 * kPi;
  x += start;
  for (const Sinus& s : sinuses_) {
    if (x <= s.theta_b) {
      t = std::clamp((x - s.theta_a) / (s.theta_b - s.theta_a), 0.0, 1.0);
      return s;
    }
  }
  t = 1.0;
  return sinuses_.back();
}

double ValveAnatomy::attachment_height(double theta) const {
  double t = 0.0;
  const Sinus& s = sinus_at(theta, t);
  return ((1.0 - t) * s.h_a + t * s.h_b) * (1.0 - std::sin(kPi * t));
}

double ValveAnatomy::wall_radius(double theta, double z) const {
  double t = 0.0;
  const Sinus& s = sinus_at(theta, t);
  const double z_att = ((1.0 - t) * s.h_a + t * s.h_b) * (1.0 - std::sin(kPi * t));
  double radius = pillar_radius(z);
  if (z > z_att && z < z_hi_ && z_hi_ > z_att) {
    const double height = (z - z_att) / (z_hi_ - z_att);
    const double w = std::sin(kPi * t), g = std::sin(kPi * std::pow(height, gamma_));
    radius += bulge_ * w * w * g * g;
  }
  return radius;
}

Eigen::Vector3d ValveAnatomy::root_point(double theta, double z) const {
  const double radius = wall_radius(theta, z);
  return {radius * std::cos(theta), radius * std::sin(theta), z};
}

const std::string& ValveAnatomy::leaflet_name(int k) const { return leaflets_.at(k).name; }
double ValveAnatomy::leaflet_theta1(int k) const { return leaflets_.at(k).theta1; }
double ValveAnatomy::leaflet_theta2(int k) const { return leaflets_.at(k).theta2; }
double ValveAnatomy::leaflet_thickness(int k) const { return leaflets_.at(k).thickness; }
bool ValveAnatomy::has_raphe(int k) const { return leaflets_.at(k).raphe; }

Eigen::Vector3d ValveAnatomy::attachment_point(int k, double u) const {
  const Leaflet& leaflet = leaflets_.at(k);
  const double theta = leaflet.theta1 + u * (leaflet.theta2 - leaflet.theta1);
  const double z = attachment_height(theta);
  const double radius = pillar_radius(z);
  return {radius * std::cos(theta), radius * std::sin(theta), z};
}

void ValveAnatomy::build_free_edge(Leaflet& leaflet, double drop) {
  FreeEdge& e = leaflet.edge;
  const double rc = pillar_radius(commissure_height_);
  e.c1 = on_circle(rc, leaflet.theta1);
  e.c2 = on_circle(rc, leaflet.theta2);
  e.drop = drop;
  const double gap = p_.gap.value_or(leaflet.thickness);
  // Move the coaptation point into this leaflet's side by half the gap.
  const Eigen::Vector2d d1 = (e.c1 - coaptation_).normalized(),
                        d2 = (e.c2 - coaptation_).normalized();
  Eigen::Vector2d bisector = d1 + d2;
  const double omega0 = std::acos(std::clamp(d1.dot(d2), -1.0, 1.0));
  if (bisector.norm() < 1e-9) {
    // Collinear (bicuspid chord): the side of the wall arc's midpoint.
    bisector = Eigen::Vector2d(-d1.y(), d1.x());
    const double mid = 0.5 * (leaflet.theta1 + leaflet.theta2);
    if (bisector.dot(on_circle(1.0, mid)) < 0.0) bisector = -bisector;
  } else {
    bisector.normalize();
  }
  const double shift = 0.5 * gap / std::max(std::sin(0.5 * omega0), 1e-3);
  e.p = coaptation_ + shift * bisector;

  const Eigen::Vector2d a = (e.c1 - e.p), c = (e.c2 - e.p);
  const Eigen::Vector2d u1 = a.normalized(), u2 = c.normalized();
  const double omega = std::acos(std::clamp(u1.dot(u2), -1.0, 1.0));
  e.radius = 0.0;
  e.t1 = e.t2 = e.p;
  e.arc = 0.0;
  // Round the free edge where it turns at the coaptation point; a turn under 10 deg (the
  // bicuspid chord, bent only by the gap) is left as it is.
  if (p_.fillet_radius > 0.0 && omega < kPi - 10.0 * kPi / 180.0) {
    double t = p_.fillet_radius / std::tan(0.5 * omega);
    t = std::min(t, 0.45 * std::min(a.norm(), c.norm()));
    e.radius = t * std::tan(0.5 * omega);
    e.t1 = e.p + t * u1;
    e.t2 = e.p + t * u2;
    e.centre = e.p + (e.radius / std::sin(0.5 * omega)) * (u1 + u2).normalized();
    const Eigen::Vector2d r1 = e.t1 - e.centre, r2 = e.t2 - e.centre;
    e.arc_start = std::atan2(r1.y(), r1.x());
    e.arc_sweep = (cross2(r1, r2) >= 0.0 ? 1.0 : -1.0) * (kPi - omega);
    e.arc = e.radius * (kPi - omega);
  }
  e.l1 = (e.t1 - e.c1).norm();
  e.l2 = (e.c2 - e.t2).norm();
}

Eigen::Vector2d ValveAnatomy::free_edge_xy(const Leaflet& leaflet, double u) const {
  const FreeEdge& e = leaflet.edge;
  const double total = e.l1 + e.arc + e.l2;
  const double l = std::clamp(u, 0.0, 1.0) * total;
  if (l <= e.l1) return e.c1 + (e.l1 > 0 ? l / e.l1 : 0.0) * (e.t1 - e.c1);
  if (l <= e.l1 + e.arc) {
    const double phi = e.arc_start + e.arc_sweep * (l - e.l1) / e.arc;
    return e.centre + e.radius * Eigen::Vector2d(std::cos(phi), std::sin(phi));
  }
  return e.t2 + (e.l2 > 0 ? (l - e.l1 - e.arc) / e.l2 : 1.0) * (e.c2 - e.t2);
}

Eigen::Vector3d ValveAnatomy::free_edge_point(int k, double u) const {
  const Leaflet& leaflet = leaflets_.at(k);
  const Eigen::Vector2d xy = free_edge_xy(leaflet, u);
  const double z = commissure_height_ - leaflet.edge.drop * std::sin(kPi * u);
  return {xy.x(), xy.y(), z + raphe_ridge(leaflet, u, 1.0)};
}

double ValveAnatomy::raphe_ridge(const Leaflet& leaflet, double u, double v) const {
  if (!leaflet.raphe) return 0.0;
  const RapheParameters& raphe = p_.raphe;
  const double v0 = 1.0 - raphe.length_fraction;
  if (v <= v0) return 0.0;
  const double ramp = smoothstep((v - v0) / (0.25 * raphe.length_fraction));
  // Distance across the ridge: u measured along the leaflet, whose width at v blends the
  // attachment and free-edge lengths.
  const double radius = pillar_radius(0.5 * commissure_height_);
  const double width_attach = radius * (leaflet.theta2 - leaflet.theta1);
  const double width_free = leaflet.edge.l1 + leaflet.edge.arc + leaflet.edge.l2;
  const double across = (u - 0.5) * ((1.0 - v) * width_attach + v * width_free);
  return raphe.height * ramp * std::exp(-(across * across) / (raphe.width * raphe.width));
}

Eigen::Vector3d ValveAnatomy::leaflet_point(int k, double u, double v) const {
  const Leaflet& leaflet = leaflets_.at(k);
  const Eigen::Vector3d a = attachment_point(k, u);
  const Eigen::Vector2d f_xy = free_edge_xy(leaflet, u);
  const double f_z = commissure_height_ - leaflet.edge.drop * std::sin(kPi * u);
  Eigen::Vector3d point;
  point.head<2>() = (1.0 - v) * a.head<2>() + v * f_xy;
  point.z() = (1.0 - v) * a.z() + v * f_z - leaflet.belly * std::sin(kPi * u) * std::sin(kPi * v) +
              raphe_ridge(leaflet, u, v);
  return point;
}

Eigen::Vector3d ValveAnatomy::leaflet_normal(int k, double u, double v) const {
  const double h = 1e-6;
  const double u0 = std::clamp(u, h, 1.0 - h), v0 = std::clamp(v, h, 1.0 - h);
  const Eigen::Vector3d su = leaflet_point(k, u0 + h, v0) - leaflet_point(k, u0 - h, v0);
  const Eigen::Vector3d sv = leaflet_point(k, u0, v0 + h) - leaflet_point(k, u0, v0 - h);
  Eigen::Vector3d n = su.cross(sv);
  const double norm = n.norm();
  return norm > 0.0 ? Eigen::Vector3d(n / norm) : Eigen::Vector3d::UnitZ();
}

double ValveAnatomy::thickness_at(int k, double u, double v) const {
  const Leaflet& leaflet = leaflets_.at(k);
  if (!leaflet.raphe || p_.raphe.height <= 0.0) return leaflet.thickness;
  return leaflet.thickness * (1.0 + raphe_ridge(leaflet, u, v) / p_.raphe.height);
}

double ValveAnatomy::free_edge_length_for(const Leaflet& leaflet) const {
  const int n = 2000;
  double length = 0.0;
  auto point = [&](double u) {
    const Eigen::Vector2d xy = free_edge_xy(leaflet, u);
    return Eigen::Vector3d(
        xy.x(), xy.y(),
        commissure_height_ - leaflet.edge.drop * std::sin(kPi * u) + raphe_ridge(leaflet, u, 1.0));
  };
  Eigen::Vector3d previous = point(0.0);
  for (int i = 1; i <= n; ++i) {
    const Eigen::Vector3d next = point(static_cast<double>(i) / n);
    length += (next - previous).norm();
    previous = next;
  }
  return length;
}

double ValveAnatomy::free_edge_length(int k) const { return free_edge_length_for(leaflets_.at(k)); }

std::vector<Landmark> ValveAnatomy::landmarks() const {
  std::vector<Landmark> out;
  const double H = commissure_height_;
  const double rc = pillar_radius(H);
  const std::size_t n = leaflets_.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Leaflet& a = leaflets_[k];
    const Leaflet& b = leaflets_[(k + 1) % n];
    const Eigen::Vector2d c = on_circle(rc, a.theta2);
    out.push_back({"commissure-" + a.name + "-" + b.name, {c.x(), c.y(), H}});
  }
  for (std::size_t i = 0; i < sinuses_.size(); ++i) {
    const Sinus& s = sinuses_[i];
    const double mid = 0.5 * (s.theta_a + s.theta_b);
    const Eigen::Vector2d c = on_circle(pillar_radius(0.0), mid);
    out.push_back({"nadir-" + s.name, {c.x(), c.y(), 0.0}});
    const Sinus& next = sinuses_[(i + 1) % sinuses_.size()];
    if (s.h_b < H && next.h_a < H) {  // a vestigial (fused) commissure
      const Eigen::Vector2d f = on_circle(pillar_radius(s.h_b), s.theta_b);
      out.push_back({"fused-commissure-" + s.name + "-" + next.name, {f.x(), f.y(), s.h_b}});
    }
  }
  out.push_back({"annulus-centre", Eigen::Vector3d::Zero()});
  out.push_back({"stj-centre", {0.0, 0.0, z_hi_}});
  out.push_back({"coaptation", {coaptation_.x(), coaptation_.y(), coaptation_height_}});
  for (std::size_t k = 0; k < n; ++k) {
    if (!leaflets_[k].raphe) continue;
    const int kk = static_cast<int>(k);
    out.push_back({"raphe-free-edge", leaflet_point(kk, 0.5, 1.0)});
    out.push_back({"raphe-end", leaflet_point(kk, 0.5, 1.0 - p_.raphe.length_fraction)});
  }
  return out;
}

LeafletMesh ValveAnatomy::leaflet_mesh(int k, int nu, int nv) const {
  if (nu < 2 || nv < 1 || static_cast<double>(nu) * (nv + 1) > 1e8) {
    throw std::invalid_argument("leaflet_mesh: nu >= 2, nv >= 1, at most 1e8 vertices");
  }
  LeafletMesh out;
  const Eigen::Index columns = nu - 1;  // interior columns 1..nu-1
  const Eigen::Index rows = nv + 1;
  const Eigen::Index count = 2 + columns * rows;
  out.surface.points.resize(3, count);
  out.uv.resize(2, count);
  out.surface.points.col(0) = leaflet_point(k, 0.0, 0.0);
  out.uv.col(0) = Eigen::Vector2d(0.0, 0.0);
  out.surface.points.col(1) = leaflet_point(k, 1.0, 0.0);
  out.uv.col(1) = Eigen::Vector2d(1.0, 0.0);
  auto id = [&](int i, int j) { return static_cast<std::int32_t>(2 + (i - 1) * rows + j); };
  for (int i = 1; i < nu; ++i) {
    for (int j = 0; j <= nv; ++j) {
      const double u = static_cast<double>(i) / nu, v = static_cast<double>(j) / nv;
      out.surface.points.col(id(i, j)) = leaflet_point(k, u, v);
      out.uv.col(id(i, j)) = Eigen::Vector2d(u, v);
    }
  }
  auto& tris = out.surface.triangles;
  for (int j = 0; j < nv; ++j) {
    tris.push_back({0, id(1, j), id(1, j + 1)});
    tris.push_back({id(nu - 1, j), 1, id(nu - 1, j + 1)});
    for (int i = 1; i + 1 < nu; ++i) {
      tris.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      tris.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  out.surface.source = "synthetic leaflet " + leaflets_.at(k).name;
  return out;
}

RootMesh ValveAnatomy::root_mesh(int n_theta, int n_z) const {
  if (n_theta < 3 || n_z < 1 || static_cast<double>(n_theta) * (n_z + 1) > 1e8) {
    throw std::invalid_argument("root_mesh: n_theta >= 3, n_z >= 1, at most 1e8 vertices");
  }
  RootMesh out;
  const Eigen::Index count = static_cast<Eigen::Index>(n_theta) * (n_z + 1);
  out.surface.points.resize(3, count);
  out.theta_z.resize(2, count);
  const double theta0 = leaflets_.front().theta1;  // commissures on grid lines
  const double z0 = root_z_min(), z1 = root_z_max();
  auto id = [&](int i, int j) { return static_cast<std::int32_t>(j * n_theta + (i % n_theta)); };
  for (int j = 0; j <= n_z; ++j) {
    const double z = z0 + (z1 - z0) * j / n_z;
    for (int i = 0; i < n_theta; ++i) {
      const double theta = theta0 + 2 * kPi * i / n_theta;
      out.surface.points.col(id(i, j)) = root_point(theta, z);
      out.theta_z.col(id(i, j)) = Eigen::Vector2d(theta, z);
    }
  }
  for (int j = 0; j < n_z; ++j) {
    for (int i = 0; i < n_theta; ++i) {
      out.surface.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      out.surface.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  out.surface.source = "synthetic root lumen";
  return out;
}

}  // namespace valvesim::synth
