// Surface tractions of immersed bodies (see traction.hpp; thesis sec. 2.1, eq. 12-13).
//
// On each fluid side s of a triangle, at the surface point x_s with the unit normal n_s that
// points from the body into the fluid, every field psi (p and each velocity component) is fitted
// in local coordinates r = (x - x_s) / h (h the largest spacing of the cell holding x_s) by the
// quadratic of eq. 12,
//   psi(r) = a + b r_x + c r_y + d r_z + e r_x r_y + f r_x r_z + g r_y r_z
//              + i r_x^2 + j r_y^2 + k r_z^2,
// by weighted least squares over the fluid points of that side within fit_radius_cells * h of
// x_s (weights 1 / (1/4 + |r|^2)). A velocity component also satisfies the no-slip condition
// psi(x_s) = the body's velocity exactly: a is fixed and the other coefficients fitted to
// psi - a. Then p_s = a_p, (grad u)_cj = (b, c, d)_{u_c} / h, D = (grad u + grad u^T) / 2 and
// the traction on the body (eq. 13; the thesis' (2,3) entry should read mu (d_v + c_w)):
//   t = (-p_s I + 2 mu D) n_s.
// With wall_pressure_gradient (the default) the pressure fit also satisfies, as one row
// weighted 1000 times the largest sample weight, the normal momentum balance at a no-slip
// wall: (b, c, d)_p . n_s / h = (mu lap u + rho f - rho a_body) . n_s, with
// lap u_c = 2 (i + j + k)_{u_c} / h^2 from the velocity fits (only when all three are
// quadratic), f = FlowView::body_force and a_body the surface's acceleration at x_s.
// The fits solve with column-pivoting QR and fall back to fewer terms when a fit has too few
// points (under 1.5 per coefficient) or is rank-deficient: quadratic -> linear -> constant
// (the velocity gradient is then zero: no shear); before leaving the quadratic, it is tried
// once more on a 1.5 times larger ball (a surface along a grid plane may see only two layers
// of points, which do not determine the quadratic terms across it). A side whose pressure fit
// finds no point is not evaluated (valid = 0). Each side is evaluated by the rank that owns
// the cell holding its x_s, and the fit points are kept within the layout's ghost width (in
// indices) of that cell, which covers the first ball: every rank fits exactly what the
// serial run fits (the larger ball is cut there, on every rank alike). The two sides of a
// thin body may thus be evaluated by different ranks.
//
// Fluid points of a side: state kFluid, inside the domain (no mirrored wall ghosts),
// (x - x_s).n_s > -tol (tol = h / 2; kThin: min(h / 2, half_thickness), so that the other
// face of a plate, 2 half_thickness away, is never reached) and, for the pressure, cells that
// the Poisson problem reaches through at least one fluid interior face (isolated cells keep an
// arbitrary pressure). Triangles whose centroid lies outside the domain (also along periodic
// axes: their images inside are other triangles) are not evaluated.
//
// control_volume_force: the momentum balance over the box of cells, on the staggered grid.
// Each box face is split into the faces of its cells; a cell face normal to d is the point of
// the velocity component d at that face, and the rank owning that point evaluates it (along a
// periodic axis the face index is wrapped first). On that face: u_d as stored, the other
// components averaged from their 4 nearest points, p linearly interpolated between the two cell
// centres (extrapolated from the two inner cells on a domain wall), tau = mu (grad u +
// grad u^T) by central differences (one-sided for du_d/dx_d on a wall). The volume term uses
// the owned cells of the box, with cell-centred velocities averaged from the two faces. The
// balance of traction.hpp has no body-force term: under a body force f the fluid inside the
// box also takes int rho f dV, which the caller adds (FlowView does not carry f).
#include "solver/ib/traction.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "common/core/error.hpp"

namespace valvesim::ib {

namespace {

using grid::GridIndex;
using grid::IndexBox;
using grid::PointState;

void check_flow(const FlowView& flow, const char* what) {
  if (flow.axes == nullptr || flow.layout == nullptr || flow.constraints == nullptr ||
      flow.values == nullptr) {
    throw Error(fmt::format("{}: the FlowView is incomplete (axes, layout, constraints and "
                            "values must all be set)",
                            what),
                {},
                "fill every pointer of the FlowView (FluidSolver::layout(), immersed(), "
                "local_fields().values)");
  }
  for (int c = 0; c < 4; ++c) {
    const long n = flow.layout->readable[c].size();
    if (static_cast<long>((*flow.values)[c].size()) != n ||
        static_cast<long>(flow.constraints->state[c].size()) != n) {
      throw Error(
          fmt::format("{}: point set {} has {} values and {} states for {} readable "
                      "points",
                      what, c, (*flow.values)[c].size(), flow.constraints->state[c].size(), n),
          {},
          "build the FlowView from one solver's layout(), immersed() and "
          "local_fields()");
    }
  }
}

/// Coordinates of the usable points of set c (readable; along walled axes only the points
/// inside the domain: faces 0..n of the own direction, cells 0..n-1 of the others).
struct SetGeometry {
  std::array<int, 3> first{};
  std::array<std::vector<double>, 3> coord;
};

std::array<SetGeometry, 4> set_geometry(const FlowView& flow) {
  std::array<SetGeometry, 4> out;
  for (int c = 0; c < 4; ++c) {
    const IndexBox& r = flow.layout->readable[c];
    for (int d = 0; d < 3; ++d) {
      const grid::Axis& a = (*flow.axes)[d];
      int lo = r.lo[d], hi = r.hi[d];
      if (!a.periodic) {
        lo = std::max(lo, 0);
        hi = std::min(hi, d == c ? a.cells() + 1 : a.cells());
      }
      out[c].first[d] = lo;
      for (int i = lo; i < hi; ++i) out[c].coord[d].push_back(node_coordinate(a, i, d == c));
    }
  }
  return out;
}

/// The cell index holding x along a (clamped to the domain; periodic axes wrap).
int cell_of(const grid::Axis& a, double x) {
  if (a.periodic)
    x = a.lo() + std::fmod(std::fmod(x - a.lo(), a.length()) + a.length(), a.length());
  const int i =
      static_cast<int>(std::upper_bound(a.faces.begin(), a.faces.end(), x) - a.faces.begin()) - 1;
  return std::clamp(i, 0, a.cells() - 1);
}

struct Sample {
  Eigen::Vector3d r;  ///< (x - x_s) / h
  double value = 0;
  double weight = 0;
};

long point_at(const FlowView& flow, int c, const GridIndex& i) {
  return flow.layout->readable[c].linear(i);
}

bool is_fluid(const FlowView& flow, int c, const GridIndex& i) {
  if (!flow.layout->readable[c].contains(i)) return false;
  return flow.constraints->state[c][static_cast<std::size_t>(point_at(flow, c, i))] ==
         PointState::kFluid;
}

/// A fluid cell that the Poisson problem reaches: at least one of its faces is a fluid
/// velocity point that is not a wall's boundary face.
bool coupled_cell(const FlowView& flow, const GridIndex& i) {
  for (int d = 0; d < 3; ++d) {
    const grid::Axis& a = (*flow.axes)[d];
    for (int o = 0; o < 2; ++o) {
      GridIndex f = i;
      f[d] += o;
      if (!a.periodic && (f[d] <= 0 || f[d] >= a.cells())) continue;
      if (is_fluid(flow, d, f)) return true;
    }
  }
  return false;
}

/// The fluid points of set c near x_s on the side n_s points to.
std::vector<Sample> gather(const FlowView& flow, const SetGeometry& g, int c,
                           const Eigen::Vector3d& xs, const Eigen::Vector3d& ns, double h,
                           double radius, double tol, const GridIndex& cell, int reach) {
  std::array<int, 3> lo{}, hi{};
  for (int d = 0; d < 3; ++d) {
    const auto& x = g.coord[d];
    lo[d] = static_cast<int>(std::lower_bound(x.begin(), x.end(), xs[d] - radius) - x.begin());
    hi[d] = static_cast<int>(std::upper_bound(x.begin(), x.end(), xs[d] + radius) - x.begin());
    // Within `reach` indices of the cell holding xs: what the evaluating rank reads.
    lo[d] = std::max(lo[d], cell[d] - reach - g.first[d]);
    hi[d] = std::min(hi[d], cell[d] + reach + 1 - g.first[d]);
  }
  std::vector<Sample> out;
  const auto& values = (*flow.values)[c];
  std::array<int, 3> k{};
  for (k[2] = lo[2]; k[2] < hi[2]; ++k[2])
    for (k[1] = lo[1]; k[1] < hi[1]; ++k[1])
      for (k[0] = lo[0]; k[0] < hi[0]; ++k[0]) {
        const Eigen::Vector3d x(g.coord[0][k[0]], g.coord[1][k[1]], g.coord[2][k[2]]);
        const Eigen::Vector3d dx = x - xs;
        if (dx.squaredNorm() > radius * radius || dx.dot(ns) <= -tol) continue;
        const GridIndex i{g.first[0] + k[0], g.first[1] + k[1], g.first[2] + k[2]};
        if (!is_fluid(flow, c, i)) continue;
        if (c == 3 && !coupled_cell(flow, i)) continue;
        Sample s;
        s.r = dx / h;
        s.value = values[static_cast<std::size_t>(point_at(flow, c, i))];
        s.weight = 1.0 / (0.25 + s.r.squaredNorm());
        out.push_back(s);
      }
  return out;
}

/// Value and gradient at r = 0 of a fitted polynomial.
struct LocalFit {
  int order = -1;  ///< 2 quadratic, 1 linear, 0 constant, -1 no fit
  double value = 0;
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();  ///< per physical length
  double laplacian = NAN;  ///< per physical length squared (quadratic fits only)
};

/// A condition on the fitted gradient at r = 0: gradient . normal = value.
struct SlopeCondition {
  Eigen::Vector3d normal;
  double value = 0;
};

void basis(const Eigen::Vector3d& r, int order, double* out) {
  out[0] = 1;
  if (order < 1) return;
  out[1] = r[0];
  out[2] = r[1];
  out[3] = r[2];
  if (order < 2) return;
  out[4] = r[0] * r[1];
  out[5] = r[0] * r[2];
  out[6] = r[1] * r[2];
  out[7] = r[0] * r[0];
  out[8] = r[1] * r[1];
  out[9] = r[2] * r[2];
}

/// True when the samples' coordinates (with r = 0 when `with_origin`) take at least `levels`
/// distinct values along each axis.
bool enough_levels(const std::vector<Sample>& samples, int levels, bool with_origin) {
  for (int d = 0; d < 3; ++d) {
    std::vector<double> v;
    v.reserve(samples.size() + 1);
    if (with_origin) v.push_back(0.0);
    for (const Sample& s : samples) v.push_back(s.r[d]);
    std::sort(v.begin(), v.end());
    int distinct = v.empty() ? 0 : 1;
    for (std::size_t k = 1; k < v.size() && distinct < levels; ++k)
      if (v[k] - v[k - 1] > 1e-6) ++distinct;
    if (distinct < levels) return false;
  }
  return true;
}

/// Weighted least-squares fit (eq. 12) of the samples, of the highest order from 2 down to
/// `lowest` that has enough points and full rank; `fixed` imposes the value at r = 0.
LocalFit fit(const std::vector<Sample>& samples, double h, std::optional<double> fixed, int lowest,
             std::optional<SlopeCondition> slope = std::nullopt) {
  const int skip = fixed ? 1 : 0;
  const int m = static_cast<int>(samples.size());
  for (int order = 2; order >= lowest; --order) {
    const int terms = order == 2 ? 10 : order == 1 ? 4 : 1;
    const int unknowns = terms - skip;
    LocalFit out;
    out.order = order;
    if (unknowns == 0) {  // constant with a fixed value: nothing to fit
      out.value = *fixed;
      return out;
    }
    if (2 * m < 3 * unknowns && order > 0) continue;  // under 1.5 points per coefficient
    if (m < unknowns) continue;
    // A polynomial of this order along each axis needs order + 1 distinct coordinates (the
    // surface point counts when its value is fixed). Otherwise the fit is singular in exact
    // arithmetic and the rank test below sees only rounding: e.g. a slab two cells thick.
    if (order > 0 && !enough_levels(samples, order + 1, fixed.has_value())) continue;
    const bool with_slope = slope.has_value() && order >= 1;
    Eigen::MatrixXd a(m + (with_slope ? 1 : 0), unknowns);
    Eigen::VectorXd b(a.rows());
    double row[10];
    double wmax = 0;
    for (int k = 0; k < m; ++k) {
      const Sample& s = samples[static_cast<std::size_t>(k)];
      const double sw = std::sqrt(s.weight);
      wmax = std::max(wmax, sw);
      basis(s.r, order, row);
      for (int j = 0; j < unknowns; ++j) a(k, j) = sw * row[j + skip];
      b[k] = sw * (s.value - (fixed ? *fixed : 0.0));
    }
    if (with_slope) {  // b r_x + c r_y + d r_z has the gradient (b, c, d) / h
      const double w = 1e3 * wmax;
      a.row(m).setZero();
      for (int d = 0; d < 3; ++d) a(m, 1 + d - skip) = w * slope->normal[d];
      b[m] = w * slope->value * h;
    }
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
    qr.setThreshold(1e-9);
    if (qr.rank() < unknowns) continue;
    const Eigen::VectorXd coef = qr.solve(b);
    out.value = fixed ? *fixed : coef[0];
    if (order >= 1)
      for (int d = 0; d < 3; ++d) out.gradient[d] = coef[1 + d - skip] / h;
    if (order == 2)
      out.laplacian = 2 * (coef[7 - skip] + coef[8 - skip] + coef[9 - skip]) / (h * h);
    return out;
  }
  return {};
}

/// A surface quantity at x on triangle t: the field when set, else the mean of the
/// triangle's vertex values (none given: zero).
Eigen::Vector3d surface_value(const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& field,
                              const Eigen::Matrix3Xd& per_vertex, const Body& body, std::size_t t,
                              const Eigen::Vector3d& x) {
  if (field) return field(x);
  if (per_vertex.cols() == 0) return Eigen::Vector3d::Zero();
  const auto& tri = body.surface.triangles[t];
  return (per_vertex.col(tri[0]) + per_vertex.col(tri[1]) + per_vertex.col(tri[2])) / 3.0;
}

Eigen::Vector3d body_velocity(const Body& body, std::size_t t, const Eigen::Vector3d& x) {
  return surface_value(body.velocity_field, body.vertex_velocity, body, t, x);
}

Eigen::Vector3d body_acceleration(const Body& body, std::size_t t, const Eigen::Vector3d& x) {
  return surface_value(body.acceleration_field, body.vertex_acceleration, body, t, x);
}

}  // namespace

SurfaceTractions compute_tractions(const FlowView& flow, const Body& body, double half_thickness,
                                   const TractionOptions& options) {
  check_flow(flow, "compute_tractions");
  if (!(options.fit_radius_cells >= 1.5)) {
    throw Error(
        fmt::format("the traction fit radius of {} cells is too small", options.fit_radius_cells),
        {}, "use a fit radius of at least 1.5 cells (2.5 is the default)");
  }
  if (body.kind == SurfaceKind::kThin && !(half_thickness > 0)) {
    throw Error(
        fmt::format("body '{}' is thin but its half thickness is {}", body.name, half_thickness),
        {}, "pass ImmersedBoundary::half_thickness(b) of the body");
  }
  const std::pair<const Eigen::Matrix3Xd*, const char*> per_vertex[] = {
      {&body.vertex_velocity, "velocities"}, {&body.vertex_acceleration, "accelerations"}};
  for (const auto& [values, what] : per_vertex) {
    if (values->cols() != 0 &&
        values->cols() != static_cast<Eigen::Index>(body.surface.num_points())) {
      throw Error(fmt::format("body '{}' has {} vertex {} for {} vertices", body.name,
                              values->cols(), what, body.surface.num_points()));
    }
  }
  const auto& axes = *flow.axes;
  const std::array<SetGeometry, 4> geometry = set_geometry(flow);
  const std::size_t nt = body.surface.num_triangles();
  const auto ntri = static_cast<Eigen::Index>(nt);
  SurfaceTractions out;
  for (int s = 0; s < 2; ++s) {
    out.traction[s] = Eigen::Matrix3Xd::Zero(3, ntri);
    out.pressure[s] = Eigen::VectorXd::Zero(ntri);
    out.valid[s].assign(nt, 0);
    out.pressure_fit[s].assign(nt, {});
  }
  out.owned.assign(nt, 0);
  const double mu = flow.viscosity;
  // Index reach of the fit points around the evaluating cell: the layout's ghost width, so
  // every rank fits what the serial run fits.
  int reach = std::numeric_limits<int>::max();
  {
    const IndexBox& own = flow.layout->owned[3];
    const IndexBox& r = flow.layout->readable[3];
    for (int d = 0; d < 3; ++d) reach = std::min({reach, own.lo[d] - r.lo[d], r.hi[d] - own.hi[d]});
    reach = std::max(reach, 1);
  }

  for (std::size_t t = 0; t < nt; ++t) {
    const auto& tri = body.surface.triangles[t];
    const Eigen::Vector3d a = body.surface.points.col(tri[0]);
    const Eigen::Vector3d b = body.surface.points.col(tri[1]);
    const Eigen::Vector3d c = body.surface.points.col(tri[2]);
    const Eigen::Vector3d centroid = (a + b + c) / 3.0;
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    const double area = 0.5 * cross.norm();
    if (!(area > 0)) continue;
    const Eigen::Vector3d normal = cross.normalized();
    bool inside = true;
    for (int d = 0; d < 3; ++d) {
      const grid::Axis& ax = axes[d];
      if (!(centroid[d] >= ax.lo() && centroid[d] < ax.hi())) inside = false;
    }
    if (!inside) continue;

    for (int side = 0; side < 2; ++side) {
      if (body.kind == SurfaceKind::kSolid && side == 1) continue;
      if (body.kind == SurfaceKind::kLumen && side == 0) continue;
      const Eigen::Vector3d ns = side == 0 ? normal : Eigen::Vector3d(-normal);
      const Eigen::Vector3d xs = body.kind == SurfaceKind::kThin
                                     ? Eigen::Vector3d(centroid + half_thickness * ns)
                                     : centroid;
      // The rank that owns the cell holding xs evaluates this side.
      GridIndex cell{};
      for (int d = 0; d < 3; ++d) cell[d] = cell_of(axes[d], xs[d]);
      if (!flow.layout->owned[3].contains(cell)) continue;
      out.owned[t] = 1;
      double h = 0;
      for (int d = 0; d < 3; ++d) h = std::max(h, axes[d].width(cell_of(axes[d], xs[d])));
      const double radius = options.fit_radius_cells * h;
      const double tol =
          body.kind == SurfaceKind::kThin ? std::min(0.5 * h, half_thickness) : 0.5 * h;

      // Quadratic on the points within the radius; where they do not determine one (e.g. a
      // surface along a grid plane sees only two layers of cells), quadratic on a 1.5 times
      // larger ball; else the lower orders on the first points.
      // `used` (when given) receives the samples of the fit returned and their ball.
      auto fit_set = [&](int set, std::optional<double> fixed, std::optional<SlopeCondition> slope,
                         std::vector<Sample>* used = nullptr, double* used_radius = nullptr) {
        std::vector<Sample> near =
            gather(flow, geometry[set], set, xs, ns, h, radius, tol, cell, reach);
        LocalFit f = fit(near, h, fixed, 2, slope);
        if (f.order != 2) {
          std::vector<Sample> far =
              gather(flow, geometry[set], set, xs, ns, h, 1.5 * radius, tol, cell, reach);
          f = fit(far, h, fixed, 2, slope);
          if (f.order == 2) {
            if (used) *used = std::move(far);
            if (used_radius) *used_radius = 1.5 * radius;
            return f;
          }
          f = fit(near, h, fixed, 0, slope);
        }
        if (used) *used = std::move(near);
        if (used_radius) *used_radius = radius;
        return f;
      };
      const Eigen::Vector3d ub = body_velocity(body, t, xs);
      Eigen::Matrix3d grad;  // grad(c, j) = d u_c / d x_j
      Eigen::Vector3d laplacian;
      bool have_laplacian = true;
      for (int comp = 0; comp < 3; ++comp) {
        const LocalFit f = fit_set(comp, ub[comp], std::nullopt);
        grad.row(comp) = f.gradient;
        laplacian[comp] = f.laplacian;
        have_laplacian = have_laplacian && f.order == 2;
      }
      std::optional<SlopeCondition> slope;
      if (options.wall_pressure_gradient && have_laplacian) {
        // The normal momentum balance at a no-slip wall: dp/dn = (mu lap u + rho f - rho a).n.
        Eigen::Vector3d g = mu * laplacian;
        if (flow.body_force) g += flow.density * flow.body_force(xs);
        g -= flow.density * body_acceleration(body, t, xs);
        slope = SlopeCondition{ns, g.dot(ns)};
      }
      std::vector<Sample> samples;
      SurfaceTractions::FitInfo& info = out.pressure_fit[side][t];
      const LocalFit pf = fit_set(3, std::nullopt, slope, &samples, &info.radius);
      info.order = pf.order;
      info.samples = static_cast<int>(samples.size());
      for (std::size_t k = 0; k < samples.size(); ++k) {
        info.p_min = k == 0 ? samples[k].value : std::min(info.p_min, samples[k].value);
        info.p_max = k == 0 ? samples[k].value : std::max(info.p_max, samples[k].value);
      }
      if (pf.order < 0) continue;
      const Eigen::Vector3d traction = -pf.value * ns + mu * (grad + grad.transpose()) * ns;
      out.traction[side].col(static_cast<Eigen::Index>(t)) = traction;
      out.pressure[side][static_cast<Eigen::Index>(t)] = pf.value;
      out.valid[side][t] = 1;
      out.force += area * traction;
      out.moment += (xs - options.moment_center).cross(area * traction);
    }
  }
  return out;
}

namespace {

/// Reads value `c` at index i; the index must be readable.
double value_at(const FlowView& flow, const std::array<std::vector<double>, 4>& values, int c,
                const GridIndex& i) {
  if (!flow.layout->readable[c].contains(i)) {
    throw Error(fmt::format("control_volume_force needs point ({}, {}, {}) of set {}, which this "
                            "rank cannot read",
                            i[0], i[1], i[2], c),
                {}, "keep the box at least 1 cell away from the edge of the rank's ghost layers");
  }
  return values[c][static_cast<std::size_t>(flow.layout->readable[c].linear(i))];
}

GridIndex shift(GridIndex i, int d, int o) {
  i[d] += o;
  return i;
}

}  // namespace

Eigen::Vector3d control_volume_force(const FlowView& flow,
                                     const std::array<std::vector<double>, 4>* values_old,
                                     double dt, const grid::GridIndex& lo,
                                     const grid::GridIndex& hi) {
  check_flow(flow, "control_volume_force");
  const auto& axes = *flow.axes;
  for (int d = 0; d < 3; ++d) {
    if (!(lo[d] >= 0 && lo[d] < hi[d] && hi[d] <= axes[d].cells())) {
      throw Error(fmt::format("the control-volume box [{}, {}) x [{}, {}) x [{}, {}) is empty or "
                              "leaves the grid of {} x {} x {} cells",
                              lo[0], hi[0], lo[1], hi[1], lo[2], hi[2], axes[0].cells(),
                              axes[1].cells(), axes[2].cells()),
                  {}, "give global cell indices with 0 <= lo < hi <= cells in every direction");
    }
  }
  if (values_old != nullptr) {
    if (!(dt > 0)) {
      throw Error(fmt::format("control_volume_force: time step {} with a previous velocity", dt),
                  {}, "pass the positive time step between values_old and the current values");
    }
    for (int c = 0; c < 3; ++c)
      if ((*values_old)[c].size() != (*flow.values)[c].size()) {
        throw Error("control_volume_force: the previous velocity does not match the layout", {},
                    "take values_old from local_fields() of the same solver");
      }
  }
  const auto& v = *flow.values;
  const double rho = flow.density, mu = flow.viscosity;
  auto x_of = [&](int d, int i, bool face) { return node_coordinate(axes[d], i, face); };
  Eigen::Vector3d force = Eigen::Vector3d::Zero();

  // Surface fluxes.
  for (int d = 0; d < 3; ++d) {
    const grid::Axis& ad = axes[d];
    const int n = ad.cells();
    for (int high = 0; high < 2; ++high) {
      const double sign = high ? 1.0 : -1.0;
      int f = high ? hi[d] : lo[d];
      if (ad.periodic && f == n) f = 0;
      const bool wall_lo = !ad.periodic && f == 0;
      const bool wall_hi = !ad.periodic && f == n;
      const int e1 = (d + 1) % 3, e2 = (d + 2) % 3;
      GridIndex i{};
      i[d] = f;
      for (i[e2] = lo[e2]; i[e2] < hi[e2]; ++i[e2])
        for (i[e1] = lo[e1]; i[e1] < hi[e1]; ++i[e1]) {
          if (!flow.layout->owned[d].contains(i)) continue;
          const double area = axes[e1].width(i[e1]) * axes[e2].width(i[e2]);
          const double xf = x_of(d, f, true);
          // Pressure on the face: between the cell centres f-1 and f, or extrapolated from
          // the two inner cells on a wall.
          double p = 0;
          {
            const int k0 = wall_lo ? 0 : wall_hi ? n - 2 : f - 1;
            const double x0 = x_of(d, k0, false), x1 = x_of(d, k0 + 1, false);
            const double p0 = value_at(flow, v, 3, shift(i, d, k0 - f));
            const double p1 = value_at(flow, v, 3, shift(i, d, k0 + 1 - f));
            p = p0 + (xf - x0) * (p1 - p0) / (x1 - x0);
          }
          const double un = value_at(flow, v, d, i);
          Eigen::Vector3d u, tau_n;  // velocity and tau e_d on the face
          u[d] = un;
          {  // d u_d / d x_d
            const int k0 = wall_lo ? f : f - 1;
            const int k1 = wall_hi ? f : f + 1;
            const double du = value_at(flow, v, d, shift(i, d, k1 - f)) -
                              value_at(flow, v, d, shift(i, d, k0 - f));
            tau_n[d] = 2 * mu * du / (x_of(d, k1, true) - x_of(d, k0, true));
          }
          for (int c : {e1, e2}) {
            // u_c at the cell centres f-1 and f (in d), at the cell centre in c.
            double uc[2];
            for (int m = 0; m < 2; ++m) {
              const GridIndex j = shift(i, d, m - 1);
              uc[m] = 0.5 * (value_at(flow, v, c, j) + value_at(flow, v, c, shift(j, c, 1)));
            }
            u[c] = 0.5 * (uc[0] + uc[1]);
            const double duc_dd = (uc[1] - uc[0]) / (x_of(d, f, false) - x_of(d, f - 1, false));
            const double dud_dc =
                (value_at(flow, v, d, shift(i, c, 1)) - value_at(flow, v, d, shift(i, c, -1))) /
                (x_of(c, i[c] + 1, false) - x_of(c, i[c] - 1, false));
            tau_n[c] = mu * (duc_dd + dud_dc);
          }
          for (int c = 0; c < 3; ++c) {
            const double flux = rho * u[c] * un + (c == d ? p : 0.0) - tau_n[c];
            force[c] -= sign * flux * area;
          }
        }
    }
  }

  // Rate of change of the momentum inside the box.
  if (values_old != nullptr) {
    const IndexBox& own = flow.layout->owned[3];
    GridIndex i{};
    for (i[2] = std::max(lo[2], own.lo[2]); i[2] < std::min(hi[2], own.hi[2]); ++i[2])
      for (i[1] = std::max(lo[1], own.lo[1]); i[1] < std::min(hi[1], own.hi[1]); ++i[1])
        for (i[0] = std::max(lo[0], own.lo[0]); i[0] < std::min(hi[0], own.hi[0]); ++i[0]) {
          const double volume = axes[0].width(i[0]) * axes[1].width(i[1]) * axes[2].width(i[2]);
          for (int c = 0; c < 3; ++c) {
            const GridIndex j = shift(i, c, 1);
            const double now = 0.5 * (value_at(flow, v, c, i) + value_at(flow, v, c, j));
            const double before =
                0.5 * (value_at(flow, *values_old, c, i) + value_at(flow, *values_old, c, j));
            force[c] -= rho * (now - before) * volume / dt;
          }
        }
  }
  return force;
}

}  // namespace valvesim::ib
